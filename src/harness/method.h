#pragma once

/// @file
/// The method plug-in interface and the registry of methods. A method is one controller with
/// its learners and estimators: it gets the measured state and the desired trajectory every
/// step and returns the torque, split into feed-forward and feedback; it is told each measured
/// sample afterwards, to learn from it or (on held-out samples) to predict it for the nMSE.
/// Adding a method means writing a class and one registration line in methods/builtin.cc;
/// the harness never changes.

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "common/eigen_types.h"
#include "sim/arm_model.h"
#include "sim/payload.h"

namespace adb::harness {

/// What a method may know about the episode when it is created.
struct MethodContext {
  const sim::ArmModel* arm = nullptr;  // the robot (immutable)
  nlohmann::json params;               // the method's validated parameters, defaults filled in
  VectorUpTo7d kp, kd;                 // the robot's PD gains (nq) [N m/rad], [N m s/rad]
  double natural_frequency = 20.0;     // of the tracking loop [rad/s]: computed-torque gains
  double damping_ratio = 1.0;          // are w^2 and 2 zeta w in acceleration units
  double dt = 1e-3;                    // control period [s]
  std::uint64_t seed = 0;              // the cell's seed, for any randomness of the method
  /// Typical spread of the learner inputs (q, qd, qdd) along the desired trajectory, floored
  /// at three standard deviations of each input's sensor noise, for normalisation (3 nq).
  Eigen::VectorXd state_scale;
  /// Typical spread of the joint torques along the trajectory (nominal robot), for
  /// normalisation (nq) [N m].
  Eigen::VectorXd torque_scale;
  /// The discrete contexts of the cell's load schedule (payload sets, with their names), for
  /// methods trained on labeled data per context. Empty for continuous schedules.
  std::vector<std::vector<sim::Payload>> contexts;
  std::vector<std::string> context_names;
  /// Episode settings: the number of periods a training phase runs by default.
  int training_iterations = 3;
  /// Control steps of the test episode (iterations x period), for methods that record it.
  long episode_steps = 0;
  /// Control steps of one trajectory period.
  long period_steps = 0;
  /// The desired trajectory over one period, sampled every few steps (at most 500 samples):
  /// column k is (q, qd, qdd) (3 nq), for methods that precompute along it (e.g. which
  /// parameters it identifies).
  Eigen::MatrixXd desired_states;
};

/// One control step's inputs. Everything measured is what the sensors report (noisy).
struct ControlInput {
  double t = 0.0;                       // time since the start of the phase [s]
  int iteration = 0;                    // trajectory period index, from 0
  VectorUpTo7d q, qd, qdd;              // measured state (nq)
  VectorUpTo7d q_des, qd_des, qdd_des;  // desired trajectory (nq)
  double gain_scale = 1.0;              // the gain schedule's factor on kp, kd this iteration
  bool feedforward_enabled = true;      // false in the pure-PD opening iterations
  /// In a training phase that learns online (TrainingRequest::online): its index in
  /// TrainingPhases(); -1 in the test episode and in the other phases.
  int training_phase = -1;
};

/// One control step's outputs; tau = tau_ff + tau_fb is applied.
struct ControlOutput {
  VectorUpTo7d tau_ff;  // feed-forward (model) torque [N m] (nq)
  VectorUpTo7d tau_fb;  // feedback (error-correcting) torque [N m] (nq)
};

/// A measured sample after a step: the state and the torque that produced its acceleration.
struct Sample {
  VectorUpTo7d q, qd, qdd, tau;  // measured (nq)
};

/// Per-step discrete context estimates a method may expose for the report (continuous
/// estimates are declared with EstimatedQuantities() and read with ReadEstimates()).
struct Estimates {
  int context = -1;               // most probable discrete context, -1 if none
  std::vector<double> posterior;  // over contexts, if any
};

/// A labeled training phase the harness runs before the test episode: `iterations` periods of
/// the trajectory under `payloads`, controlled by the method itself with feed-forward off
/// (pure PD), recording the measured samples for Train().
struct TrainingRequest {
  std::string label;                   // e.g. the context's name
  std::vector<sim::Payload> payloads;  // mounted during the phase
  int context = -1;                    // index into MethodContext::contexts, if it is one
  int iterations = 1;
  /// Run under the cell's own load schedule (a draw of its own, e.g. random switching) instead
  /// of `payloads`: unlabeled data for methods that separate contexts themselves. The true
  /// contexts stay with the harness (for the separation accuracy); `payloads` and `context`
  /// are ignored.
  bool unlabeled_schedule = false;
  /// The method learns during the phase, as it would online: the harness shows it each sample
  /// as it is measured (ObserveTraining) and, after `pd_iterations` periods of pure PD, uses its
  /// feed-forward (Control sees ControlInput::training_phase). The samples are still recorded for
  /// Train(). Off: the whole phase is pure PD and the method only learns in Train().
  bool online = false;
  int pd_iterations = 0;
};

/// Context estimates of a recorded episode computed after it (e.g. HMM smoothing, Viterbi):
/// one context index per observed sample of the test episode, in order (-1: no estimate).
struct OfflineContextEstimate {
  std::string name;          // "smoothed", "viterbi": the metric is context_accuracy_<name>
  std::vector<int> context;  // (number of Observe calls)
};

/// Samples recorded in one training phase.
struct TrainingSet {
  TrainingRequest request;
  std::vector<Sample> samples;
};

/// What a continuous estimate estimates, and so where the harness takes its truth from.
enum class EstimateKind {
  kMass,       // the total payload mass mounted [kg]; one value; truth from the load schedule
  kLoadParam,  // one inertial parameter of a named link with its payloads; one value
  kVector,     // a vector of the method's own (e.g. PIDM weights); `size` values, no truth
};

/// The ten inertial parameters of a link in the order of the link regressor
/// (sim::LinkRegressor, sim::InertialParameters): [m, m cx, m cy, m cz, Ixx, Ixy, Ixz, Iyy,
/// Iyz, Izz], in that link's frame, the inertia about its origin; their names in
/// `load.<link>.<param>` and their units.
inline constexpr int kNumInertialParams = 10;
inline constexpr const char* kInertialParamNames[kNumInertialParams] = {
    "m", "mcx", "mcy", "mcz", "ixx", "ixy", "ixz", "iyy", "iyz", "izz"};
inline constexpr const char* kInertialParamUnits[kNumInertialParams] = {
    "kg", "kg m", "kg m", "kg m", "kg m^2", "kg m^2", "kg m^2", "kg m^2", "kg m^2", "kg m^2"};

/// A continuous quantity a method estimates. Build them with MassQuantity, LoadParamQuantity
/// or VectorQuantity, which keep the name, unit and kind consistent.
struct EstimatedQuantity {
  std::string name;  // "mass", "load.<link>.<param>" or the method's own (unique per method)
  std::string unit;  // e.g. "kg", "kg m^2"; empty when dimensionless
  EstimateKind kind = EstimateKind::kVector;
  std::string link;  // kLoadParam: the name of the moving link (sim::ArmModel::FindLink)
  int param = -1;    // kLoadParam: index into kInertialParamNames
  int size = 1;      // number of values: 1 for kMass and kLoadParam
};

/// The payload mass, "mass" [kg].
EstimatedQuantity MassQuantity();
/// Inertial parameter `param` (0..9, kInertialParamNames) of link `link` with its payloads,
/// named "load.<link>.<param>".
/// @throws std::exception if `param` is out of range or `link` is empty.
EstimatedQuantity LoadParamQuantity(const std::string& link, int param);
/// All ten inertial parameters of `link`, in the regressor's order.
std::vector<EstimatedQuantity> LoadParamQuantities(const std::string& link);
/// A vector of `size` values of the method's own, without truth.
/// @throws std::exception if `size` < 1 or `name` is empty, "mass" or starts with "load.".
EstimatedQuantity VectorQuantity(const std::string& name, int size, const std::string& unit = "");
/// The number of values of `quantities` flattened in declaration order (the sum of sizes).
int EstimateSize(const std::vector<EstimatedQuantity>& quantities);

/// Continuous estimates of a recorded episode computed after it (e.g. smoothed): one row per
/// observed sample of the test episode, in order, with the values of EstimatedQuantities()
/// flattened in declaration order (columns, EstimateSize of them).
struct OfflineEstimate {
  std::string name;        // e.g. "smoothed"
  Eigen::MatrixXd values;  // (number of Observe calls) x EstimateSize(EstimatedQuantities())
};

/// What a method needs and keeps, recorded beside what it achieves (the cell's "costs"; the
/// harness adds the CPU time of training and test). Each method fills it (Method::Costs);
/// TrainingDataCosts counts the data of its training phases.
struct MethodCosts {
  /// Training data recorded before the test episode: trajectory periods and seconds, labeled
  /// (each phase under known payloads) and unlabeled (under a draw of the cell's schedule).
  double labeled_periods = 0.0, labeled_seconds = 0.0;
  double unlabeled_periods = 0.0, unlabeled_seconds = 0.0;
  /// Distinct training conditions (payload sets) of the labeled data.
  int conditions = 0;
  /// The method learns from the test episode's own samples as they come.
  bool online = false;
  /// The method uses what a real controller could not know: the true dynamics or payloads, or
  /// data of the test condition itself (the bounds). Set with Privilege().
  bool privileged = false;
  /// What is privileged, when `privileged` ("true dynamics", "true analytic regressor", ...;
  /// several joined by "; "), shown beside the bound in the report.
  std::string privileged_by;
  /// The method has no model and applies feedback alone (`pd`): the upper bound on error.
  bool feedback_only = false;
  /// Learned models the method keeps (one LWPR model, K context models, J eigen-models...).
  long models = 0;
  /// Numbers its models and estimators hold (the learned state it adapts or predicts from).
  long parameters = 0;
};

/// Marks `costs` privileged by `what` (appended to privileged_by, "; " between).
void Privilege(MethodCosts* costs, const std::string& what);

/// The costs' JSON object: {"labeled_data": {"periods", "seconds", "conditions"},
/// "unlabeled_data": {"periods", "seconds"}, "labeled", "online", "privileged",
/// "privileged_by" (a string, null when not privileged), "feedback_only", "models",
/// "parameters"}.
nlohmann::json ToJson(const MethodCosts& costs);

/// The training data of `phases` (TrainingPhases()) with periods of `period_steps` steps of
/// `dt` seconds: the labeled and unlabeled periods and seconds, the distinct labeled conditions.
MethodCosts TrainingDataCosts(const std::vector<TrainingRequest>& phases, long period_steps,
                              double dt);

/// A learning controller. One instance per cell; not shared between threads.
class Method {
 public:
  virtual ~Method() = default;

  /// Labeled phases the method wants before the test episode (none by default).
  virtual std::vector<TrainingRequest> TrainingPhases() const { return {}; }
  /// Called once with the data of every requested phase, before the episode.
  virtual void Train(const std::vector<TrainingSet>& /*sets*/) {}
  /// In an online training phase (TrainingRequest::online): the sample measured after each step
  /// of phase `phase` (its index in TrainingPhases()), to learn from as it comes.
  virtual void ObserveTraining(int /*phase*/, const Sample& /*sample*/) {}

  /// The torque for this step.
  virtual void Control(const ControlInput& in, ControlOutput* out) = 0;

  /// The sample measured after the step. If `train`, the method may learn from it; otherwise it
  /// is held out: the method must not learn from it, and writes its model's prediction of
  /// `sample.tau` from (q, qd, qdd) into `predicted` and returns true — or returns false when it
  /// has no torque model (pd).
  virtual bool Observe(const Sample& sample, bool train, Eigen::Ref<Eigen::VectorXd> predicted) = 0;

  /// Privileged information: the harness calls this whenever the plant's true payloads change
  /// (and once before the first step). Only oracle baselines may use it; every other method
  /// must ignore it.
  virtual void SetTruePayloads(const std::vector<sim::Payload>& /*payloads*/) {}

  /// Estimates for the report (none by default).
  virtual Estimates CurrentEstimates() const { return {}; }

  /// The most probable discrete context after the last observed sample, -1 if none. Called
  /// every step (after Observe), so it must be cheap and allocation-free; the default asks
  /// CurrentEstimates().
  virtual int EstimatedContext() const { return CurrentEstimates().context; }

  /// Offline context estimates over the test episode's observed samples, read once at its end
  /// (none by default).
  virtual std::vector<OfflineContextEstimate> OfflineContextEstimates() const { return {}; }

  /// For methods that separate unlabeled data into contexts: per separation iteration (the
  /// initial assignment first), the label given to every sample of the unlabeled training
  /// phases, in order. Labels are the method's own (0..K-1); the harness matches them to the
  /// true contexts by the best permutation. Empty by default. When given, the method's online
  /// and offline context estimates are read through the matching of the last iteration.
  virtual std::vector<std::vector<int>> SeparationHistory() const { return {}; }

  /// What the method needed and keeps (MethodCosts), read once at the end of the episode.
  virtual MethodCosts Costs() const { return {}; }

  /// Method-specific figures for the cell file (e.g. a learner's number of receptive fields),
  /// read once at the end of the episode.
  virtual nlohmann::json Diagnostics() const { return nlohmann::json::object(); }

  /// Warnings counted by the method's numerics (non-finite predictions...). A non-zero count
  /// marks the cell diverged.
  virtual int warnings() const { return 0; }

  /// The continuous quantities the method estimates (none by default), read once after
  /// construction: the harness records estimate and truth of each (see EstimateKind).
  virtual std::vector<EstimatedQuantity> EstimatedQuantities() const { return {}; }

  /// The current estimates after the last observed sample, flattened in the declaration order
  /// of EstimatedQuantities() into `values` (EstimateSize of them, sized by the caller). Called
  /// every step (after Observe), so it must be cheap and allocation-free.
  virtual void ReadEstimates(Eigen::Ref<Eigen::VectorXd> /*values*/) const {}

  /// Offline estimates of the same quantities over the test episode's observed samples, read
  /// once at its end (none by default).
  virtual std::vector<OfflineEstimate> OfflineEstimates() const { return {}; }

  /// For methods that estimate a body's inertial parameters (a link with its loads): the ten
  /// parameters the current estimate implies (kInertialParamNames order, those not estimated at
  /// the values the method assumes) into `pi` (10), for the physical-consistency metric; false
  /// (the default) when the method estimates no body. Called every step of the test episode
  /// (after Observe), so it must be cheap and allocation-free.
  virtual bool ReadLoadBody(Eigen::Ref<Eigen::VectorXd> /*pi*/) const { return false; }
};

/// A method's parameter: name, default and a check that returns an error message or "".
struct ParamSpec {
  std::string name;
  nlohmann::json default_value;
  std::string description;
  std::function<std::string(const nlohmann::json&)> check;  // may be empty
  /// The value may be of any JSON kind (the check decides); otherwise it must be the default's.
  bool any_kind = false;
  /// The value is a list of payloads (names of assets/payloads/<name>.json or inline payload
  /// objects): the sweep parser checks each against every robot and replaces it by its
  /// canonical object {"name", "link", "mass", "com", "inertia": [6]}, which the method reads
  /// with AttachCanonicalPayload (load_schedule.h). Two entries of the same payload are an error.
  bool payloads = false;
  /// Absent from a sweep entry, the parameter stays absent from the canonical parameters (so
  /// that adding it changes no existing cell's id); the method reads it with a fallback.
  bool optional = false;
};

/// Typed parameter specifications: each builds a ParamSpec whose default fixes the JSON kind
/// and whose check gives the message ValidateParams reports under the parameter's path
/// (`<file>: methods[j].params.<name>: <message>`).

/// true or false.
ParamSpec Bool(std::string name, bool default_value, std::string description);
/// An integer >= `min`: "must be at least <min>, got <v>".
ParamSpec IntAtLeast(std::string name, int default_value, int min, std::string description);
/// A finite number > 0: "must be positive, got <v>".
ParamSpec PositiveNumber(std::string name, double default_value, std::string description);

/// The control steps of the duration `seconds` [s] that the method parameter `name` gives,
/// rounded (a time between updates or samples): at least one control step of `dt` and at most
/// `limit_steps`, the steps of `span` (e.g. "the test episode"; no upper bound when
/// limit_steps <= 0).
/// @throws std::exception (ConfigError at "method.params.<name>", which the sweep parser
///         reports at the method's entry) for a duration shorter than a step or longer than
///         the span.
int DurationSteps(const std::string& name, double seconds, double dt, long limit_steps,
                  const std::string& span);

/// An interval of numbers; an open end excludes its bound.
struct Interval {
  double lo = 0.0;
  double hi = 1.0;
  bool lo_open = false;
  bool hi_open = false;
};
/// The interval as it reads in messages, e.g. "[0, 1]" or "(0, 1]".
std::string ToString(const Interval& range);
/// A number in `range`: "must be in [0, 1], got <v>".
ParamSpec NumberInRange(std::string name, double default_value, Interval range,
                        std::string description);

/// The message for a value that is none of `allowed`:
/// `must be "a" or "b", got <v>`.
std::string NotOneOfMessage(const std::vector<std::string>& allowed, const nlohmann::json& v);
/// One of the strings `allowed` (which must hold `default_value`).
ParamSpec OneOf(std::string name, std::string default_value, std::vector<std::string> allowed,
                std::string description);
/// A list of at least `min_count` payloads (see ParamSpec::payloads); the default lists names.
ParamSpec PayloadList(std::string name, std::vector<std::string> default_names, int min_count,
                      std::string description);

/// A JSON object, checked by MethodInfo::check_all (e.g. an embedded learner configuration);
/// the default is {}.
ParamSpec JsonObject(std::string name, std::string description);

/// The names of an enum's values, for a parameter that takes one of them: the parameter is
/// declared with OneOf(name, default, names, description) and read with Parse, so that the
/// method holds the enum and never compares the strings.
template <typename E>
class EnumNames {
 public:
  EnumNames(std::initializer_list<std::pair<std::string, E>> values) : values_(values) {}

  /// The value named `v`.
  /// @throws std::invalid_argument `must be "a" or "b", got <v>` for any other value.
  E Parse(const nlohmann::json& v) const {
    for (const auto& [name, value] : values_) {
      if (v.is_string() && v.get_ref<const std::string&>() == name) return value;
    }
    throw std::invalid_argument(NotOneOfMessage(names(), v));
  }
  /// The name of `value`.
  /// @throws std::logic_error for a value without a name.
  const std::string& Name(E value) const {
    for (const auto& [name, e] : values_) {
      if (e == value) return name;
    }
    throw std::logic_error("enum value without a name");
  }
  /// Every name, in declaration order.
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const auto& entry : values_) out.push_back(entry.first);
    return out;
  }

 private:
  std::vector<std::pair<std::string, E>> values_;
};

/// One of the names of an enum's values.
template <typename E>
ParamSpec OneOf(std::string name, E default_value, const EnumNames<E>& names,
                std::string description) {
  return OneOf(std::move(name), names.Name(default_value), names.names(), std::move(description));
}

/// A registered method.
struct MethodInfo {
  std::string name;
  std::string description;
  std::vector<ParamSpec> params;
  /// Parameters checked together (e.g. an embedded learner configuration), after the per-key
  /// checks; returns "" or a message naming the key. May be empty.
  std::function<std::string(const nlohmann::json&)> check_all;
  std::function<std::unique_ptr<Method>(const MethodContext&)> make;
  /// Whether the method applies to a load schedule: "" when it does, else the reason it does
  /// not (e.g. discrete contexts on a continuously drifting mass). Called when a sweep is parsed
  /// with the method's validated parameters and the canonical load entry (episode_config.h);
  /// such a cell is planned and recorded as not applicable, never run. Unset: it applies to
  /// every load.
  std::function<std::string(const nlohmann::json& params, const nlohmann::json& load)>
      applicability = nullptr;
};

/// The reason a method on discrete contexts does not apply to a continuous load schedule
/// (continuous, random_static, random_switch_continuous), or "" for a discrete one.
std::string DiscreteContextsApplicability(const nlohmann::json& load);

/// The contexts of a canonical discrete load schedule (static, sudden, random_switch) as
/// canonical payload objects, null for "none"; empty for a continuous one.
std::vector<nlohmann::json> LoadContexts(const nlohmann::json& load);

/// Whether two canonical payload entries are the same load (names aside; null, "none" and a
/// payload of no mass alike).
bool SameLoad(const nlohmann::json& a, const nlohmann::json& b);

/// A registry of methods. The built-in one is methods::BuiltinMethods() (methods/builtin.h);
/// the harness takes a registry as a parameter, so tests can register their own.
class MethodRegistry {
 public:
  void Register(MethodInfo info);
  /// nullptr if no method has that name.
  const MethodInfo* Find(const std::string& name) const;
  std::vector<std::string> Names() const;

  /// Fills defaults and validates `params` against the method's ParamSpecs: unknown keys, a
  /// type different from the default's, or a failed check throw ConfigError with
  /// `file` and `path + ".params." + key`.
  nlohmann::json ValidateParams(const MethodInfo& info, const nlohmann::json& params,
                                const std::string& file, const std::string& path) const;

 private:
  std::vector<MethodInfo> methods_;
};

/// The results label of a method entry: `name[key=value,...]` over the parameters the sweep
/// file gives (sorted by key, values as compact JSON, strings unquoted); just `name` when none.
std::string MethodLabel(const std::string& name, const nlohmann::json& given_params);

}  // namespace adb::harness
