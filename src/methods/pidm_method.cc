// `pidm` (paper 002): one parametric inverse-dynamics model tau = sum_j w_j f_j(q, qd, qdd)
// learned from data recorded under M training conditions (payloads), one period each under
// the robot's PD: the conditions' data aligned on common inputs (k-d trees), the aligned
// torques factorised by SVD into M x J weights and J eigen-models' targets, each eigen-model
// learned by sparse GPs (SPGP) — or, with `models: true`, the eigen-models made of the arm's
// true dynamics under the conditions (a bound). Online only the J weights adapt, by recursive
// least squares with forgetting on the measured torque, which is linear in w. Control is
// computed torque, tau = f_p(q, qd, qdd_ref; w) with qdd_ref = qdd_des + Kp e + Kv de
// (002 eq. 2), plus the low-gain PD.
//
// `spgp-test`: the paper's lower bound, one SPGP inverse model learned from one period of the
// test condition itself (the load schedule's last context), recorded along the nominal
// trajectory (tracked with the true dynamics: privileged) or under PD, then the same control
// law.

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "common/config_error.h"
#include "estimate/least_squares.h"
#include "estimate/pidm.h"
#include "harness/load_schedule.h"
#include "learn/spgp.h"
#include "methods/builtin.h"
#include "methods/feedback.h"
#include "sim/dynamics.h"

namespace adb::methods {
namespace {

using nlohmann::json;

// the numbers an SPGP model predicts from: the normalisation, and per output the inverse length
// scales, the scaled pseudo-inputs and the weights of the mean
long SpgpStateSize(const learn::SpgpModel& m) {
  long n = static_cast<long>(m.x_mean.size() + m.x_std.size() + m.y_mean.size() + m.y_std.size());
  for (const learn::SpgpOutputModel& o : m.out) {
    n += static_cast<long>(o.inv_length_scale.size() + o.scaled_pseudo_inputs.size() +
                           o.alpha.size());
  }
  return n;
}

enum class EigenModelKind { kSpgp, kTrue };
const harness::EnumNames<EigenModelKind>& EigenModelKindNames() {
  static const harness::EnumNames<EigenModelKind> names{{"spgp", EigenModelKind::kSpgp},
                                                        {"true", EigenModelKind::kTrue}};
  return names;
}

enum class InitialWeights { kZero, kFirst };
const harness::EnumNames<InitialWeights>& InitialWeightsNames() {
  static const harness::EnumNames<InitialWeights> names{{"zero", InitialWeights::kZero},
                                                        {"first", InitialWeights::kFirst}};
  return names;
}

// the parameters both methods share: the recording, the learner and the control law
struct ModelParams {
  int training_iterations = 1;    // periods per condition; 0: the episode's
  double sample_interval = 0.01;  // [s] between recorded samples
  json spgp;                      // SPGP configuration overrides
  ControlLaw controller = ControlLaw::kComputedTorque;

  static std::vector<harness::ParamSpec> Specs() {
    return {harness::IntAtLeast("training_iterations", 1, 0,
                                "trajectory periods recorded per condition under PD; 0: the "
                                "episode's training_iterations"),
            harness::PositiveNumber("sample_interval", 0.01,
                                    "time between the recorded samples the models learn from [s]"),
            harness::JsonObject("spgp", "SPGP configuration overrides (learn/spgp_config.h)"),
            harness::OneOf("controller", ControlLaw::kComputedTorque, ControlLawNames(),
                           "computed_torque (paper 002) or composite")};
  }
  static ModelParams Parse(const json& p) {
    ModelParams m;
    m.training_iterations = p.at("training_iterations").get<int>();
    m.sample_interval = p.at("sample_interval").get<double>();
    m.spgp = p.at("spgp");
    m.controller = ControlLawNames().Parse(p.at("controller"));
    return m;
  }
};

struct PidmParams {
  std::vector<json> conditions;  // canonical payloads, one per training condition
  ModelParams model;
  int dimensions = 0;  // J; 0: by `explained`
  double explained = 0.9;
  double max_alignment_distance = 0.0;  // 0: no limit
  EigenModelKind models = EigenModelKind::kSpgp;
  double forgetting = 0.99;
  double update_interval = 0.01;  // [s]
  double ridge = 1e-6;
  InitialWeights initial_weights = InitialWeights::kZero;

  static std::vector<harness::ParamSpec> Specs() {
    std::vector<harness::ParamSpec> specs = {
        harness::PayloadList("conditions", {"none", "point_0.5kg", "point_1kg", "point_2kg"}, 2,
                             "the training conditions: one payload each"),
        harness::IntAtLeast("dimensions", 0, 0,
                            "J, the number of eigen-models (at most the number of conditions); "
                            "0: the smallest J that explains `explained` of the aligned torques"),
        harness::NumberInRange("explained", 0.9, {0.0, 1.0, true, false},
                               "the fraction of the aligned torques' sum of squared singular "
                               "values the J eigen-models keep"),
        harness::NumberInRange("max_alignment_distance", 0.0,
                               {0.0, std::numeric_limits<double>::max(), false, false},
                               "a content's farthest nearest neighbour, in standard deviations of "
                               "the inputs; 0: no limit"),
        harness::OneOf("models", EigenModelKind::kSpgp, EigenModelKindNames(),
                       "the eigen-models: learned by SPGP, or the arm's true dynamics under the "
                       "conditions (a bound)"),
        harness::NumberInRange("forgetting", 0.99, {0.0, 1.0, true, false},
                               "the weights' RLS forgetting factor per update"),
        harness::PositiveNumber("update_interval", 0.01, "time between the weights' updates [s]"),
        harness::NumberInRange("ridge", 1e-6,
                               {0.0, std::numeric_limits<double>::max(), false, false},
                               "the weights' prior weight (at their initial value, in units of "
                               "the training conditions' weights)"),
        harness::OneOf("initial_weights", InitialWeights::kZero, InitialWeightsNames(),
                       "zero (the paper) or the first condition's weights")};
    for (harness::ParamSpec& s : ModelParams::Specs()) specs.push_back(std::move(s));
    return specs;
  }
  static PidmParams Parse(const json& p) {
    PidmParams a;
    for (const json& c : p.at("conditions")) a.conditions.push_back(c);
    a.model = ModelParams::Parse(p);
    a.dimensions = p.at("dimensions").get<int>();
    a.explained = p.at("explained").get<double>();
    a.max_alignment_distance = p.at("max_alignment_distance").get<double>();
    a.models = EigenModelKindNames().Parse(p.at("models"));
    a.forgetting = p.at("forgetting").get<double>();
    a.update_interval = p.at("update_interval").get<double>();
    a.ridge = p.at("ridge").get<double>();
    a.initial_weights = InitialWeightsNames().Parse(p.at("initial_weights"));
    if (a.dimensions > static_cast<int>(a.conditions.size())) {
      throw std::invalid_argument("dimensions: J = " + std::to_string(a.dimensions) +
                                  " is more than the " + std::to_string(a.conditions.size()) +
                                  " conditions");
    }
    return a;
  }
};

enum class Recording { kPd, kOracle };
const harness::EnumNames<Recording>& RecordingNames() {
  static const harness::EnumNames<Recording> names{{"pd", Recording::kPd},
                                                   {"oracle", Recording::kOracle}};
  return names;
}

struct SpgpTestParams {
  ModelParams model;
  Recording recording = Recording::kOracle;
  static std::vector<harness::ParamSpec> Specs() {
    std::vector<harness::ParamSpec> specs = ModelParams::Specs();
    specs.push_back(harness::OneOf(
        "recording", Recording::kOracle, RecordingNames(),
        "how the test condition's period is tracked while it is recorded: oracle (composite "
        "control with the true dynamics, so the data lie along the nominal trajectory: "
        "privileged, as befits a bound) or pd"));
    return specs;
  }
  static SpgpTestParams Parse(const json& p) {
    return {ModelParams::Parse(p), RecordingNames().Parse(p.at("recording"))};
  }
};

// "" or the message of the `spgp` overrides
std::string CheckSpgp(const json& params) {
  try {
    learn::ParseSpgpConfig(params.at("spgp"), "", "spgp");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

// the control steps between recorded samples: within one recorded phase
int SampleStride(const harness::MethodContext& ctx, const ModelParams& model) {
  const int periods =
      model.training_iterations > 0 ? model.training_iterations : ctx.training_iterations;
  return harness::DurationSteps("sample_interval", model.sample_interval, ctx.dt,
                                ctx.period_steps * periods,
                                "a recorded phase (training_iterations periods)");
}

// a phase of `iterations` periods recorded every `stride` steps gives at least as many samples
// as the sparse GP has pseudo-inputs
void CheckSamples(const harness::MethodContext& ctx, const ModelParams& model, int stride,
                  const learn::SpgpConfig& spgp) {
  const long samples = (ctx.period_steps * model.training_iterations + stride - 1) / stride;
  if (ctx.period_steps > 0 && samples < spgp.pseudo_inputs) {
    throw std::invalid_argument("sample_interval: " + std::to_string(model.training_iterations) +
                                " period(s) recorded every " + std::to_string(stride) +
                                " steps give " + std::to_string(samples) +
                                " samples per condition, fewer than spgp.pseudo_inputs (" +
                                std::to_string(spgp.pseudo_inputs) + ")");
  }
}

// a phase's samples every `stride` steps: inputs (q, qd, qdd) and the measured torque
estimate::ConditionData Recorded(const harness::TrainingSet& set, int n, int stride) {
  const long count = static_cast<long>(set.samples.size());
  const long kept = (count + stride - 1) / stride;
  estimate::ConditionData d;
  d.inputs.resize(3 * n, kept);
  d.outputs.resize(n, kept);
  for (long k = 0; k < kept; ++k) {
    const harness::Sample& s = set.samples[static_cast<std::size_t>(k * stride)];
    d.inputs.col(k) << s.q, s.qd, s.qdd;
    d.outputs.col(k) = s.tau;
  }
  return d;
}

// The control law around a torque model `f(x, tau)` (x = (q, qd, qdd)): computed torque
// tau_ff = f(q, qd, qdd_des), tau_fb = f(q, qd, qdd_ref) - tau_ff + PD, or composite
// tau_ff = f(q_des, qd_des, qdd_des), tau_fb = PD. Allocation-free.
class ModelControl {
 public:
  ModelControl(const harness::MethodContext& ctx, ControlLaw law)
      : n_(ctx.arm->nq),
        law_(law),
        kp_(ctx.kp),
        kd_(ctx.kd),
        w_(ctx.natural_frequency),
        zeta_(ctx.damping_ratio),
        x_(3 * n_) {}

  template <typename Model>
  int Apply(const harness::ControlInput& in, harness::ControlOutput* out, const Model& f) {
    PdFeedback(kp_, kd_, in.gain_scale, in, &out->tau_fb);
    out->tau_ff.setZero(n_);
    if (!in.feedforward_enabled) return 0;
    if (law_ == ControlLaw::kComposite) {
      x_ << in.q_des, in.qd_des, in.qdd_des;
      f(x_, &out->tau_ff);
      return ZeroIfNonFinite(&out->tau_ff);
    }
    ReferenceAcceleration(w_, zeta_, in.gain_scale, in, &qdd_ref_);
    x_ << in.q, in.qd, in.qdd_des;
    f(x_, &out->tau_ff);
    x_.tail(n_) = qdd_ref_;
    f(x_, &tau_ref_);
    if (!out->tau_ff.allFinite() || !tau_ref_.allFinite()) {
      out->tau_ff.setZero();
      return 1;
    }
    out->tau_fb += tau_ref_ - out->tau_ff;
    return 0;
  }

 private:
  int n_;
  ControlLaw law_;
  VectorUpTo7d kp_, kd_;
  double w_, zeta_;
  Eigen::VectorXd x_;
  VectorUpTo7d qdd_ref_, tau_ref_;
};

class PidmMethod final : public harness::Method {
 public:
  PidmMethod(const harness::MethodContext& ctx, const PidmParams& params)
      : ctx_(ctx),
        arm_(*ctx.arm),
        n_(ctx.arm->nq),
        params_(params),
        control_(ctx, params.model.controller),
        stride_(SampleStride(ctx, params.model)),
        update_every_(harness::DurationSteps("update_interval", params.update_interval, ctx.dt,
                                             ctx.episode_steps, "the test episode")),
        x_(3 * ctx.arm->nq) {
    if (params_.model.training_iterations <= 0) {
      params_.model.training_iterations = ctx.training_iterations;
    }
    const int M = static_cast<int>(params.conditions.size());
    for (int m = 0; m < M; ++m) {
      loads_.push_back(harness::AttachCanonicalPayload(arm_, params.conditions[m]));
      names_.push_back(params.conditions[m].value("name", "condition " + std::to_string(m)));
    }
    if (params.models == EigenModelKind::kSpgp) {
      spgp_config_ = learn::ParseSpgpConfig(params.model.spgp, "", "spgp");
      CheckSamples(ctx, params_.model, stride_, spgp_config_);
    } else {
      for (int m = 0; m < M; ++m) {
        dyn_.push_back(std::make_unique<sim::DynamicsData>(arm_));
        sim::SetPayloads(arm_, dyn_.back().get(), loads_[static_cast<std::size_t>(m)]);
      }
      u_.resize(n_, M);
      tau_m_.resize(n_);
    }
  }

  std::vector<harness::TrainingRequest> TrainingPhases() const override {
    std::vector<harness::TrainingRequest> out;
    for (std::size_t m = 0; m < loads_.size(); ++m) {
      harness::TrainingRequest r;
      r.label = names_[m];
      r.payloads = loads_[m];
      r.iterations = params_.model.training_iterations;
      out.push_back(std::move(r));
    }
    return out;
  }

  void Train(const std::vector<harness::TrainingSet>& sets) override {
    std::vector<estimate::ConditionData> data;
    for (const harness::TrainingSet& s : sets) data.push_back(Recorded(s, n_, stride_));
    // alignment in inputs normalised by their spread over all the conditions' data
    estimate::AlignmentOptions align;
    if (params_.max_alignment_distance > 0.0) align.max_distance = params_.max_alignment_distance;
    aligned_ = estimate::AlignConditions(data, align);
    if (params_.models == EigenModelKind::kTrue) {
      // the conditions' true torques at the contents, not the recorded ones
      for (Eigen::Index c = 0; c < aligned_.contents.cols(); ++c) {
        TrueTorques(aligned_.contents.col(c));
        for (int m = 0; m < static_cast<int>(dyn_.size()); ++m) {
          aligned_.torques.row(m).segment(c * n_, n_) = u_.col(m).transpose();
        }
      }
    }
    estimate::EigenModelOptions eig;
    eig.dimensions = params_.dimensions;
    eig.explained = params_.explained;
    eigen_ = estimate::ExtractEigenModels(aligned_.torques, eig);
    const int J = eigen_.dimensions();
    if (J > estimate::kMaxLinearParams) {
      throw std::invalid_argument("dimensions: J = " + std::to_string(J) + " is more than " +
                                  std::to_string(estimate::kMaxLinearParams));
    }
    if (params_.models == EigenModelKind::kSpgp) {
      for (int j = 0; j < J; ++j) {
        eidm_.push_back(learn::TrainSpgp(spgp_config_, aligned_.contents,
                                         estimate::BasisTargets(eigen_, j, n_)));
        ws_.push_back(std::make_unique<learn::SpgpWorkspace>(eidm_.back()));
      }
    }
    // the weights' estimator, at the initial weights, scaled by the conditions' weights
    Eigen::VectorXd w0 = Eigen::VectorXd::Zero(J);
    if (params_.initial_weights == InitialWeights::kFirst) w0 = eigen_.weights.row(0).transpose();
    Eigen::VectorXd scale = eigen_.weights.cwiseAbs().colwise().maxCoeff().transpose();
    for (int j = 0; j < J; ++j) scale[j] = std::max(scale[j], 1e-9);
    estimate::LeastSquaresOptions ls;
    ls.forgetting = params_.forgetting;
    ls.ridge = params_.ridge;
    rls_ = std::make_unique<estimate::SqrtInformationLeastSquares>(J, ls, w0, scale);
    w_ = w0;
    phi_.resize(n_, J);
  }

  void Control(const harness::ControlInput& in, harness::ControlOutput* out) override {
    if (!rls_) {  // a training phase: PD
      PdFeedback(ctx_.kp, ctx_.kd, in.gain_scale, in, &out->tau_fb);
      out->tau_ff.setZero(n_);
      return;
    }
    warnings_ += control_.Apply(in, out, [this](const Eigen::VectorXd& x, VectorUpTo7d* tau) {
      Regressor(x);
      tau->noalias() = phi_ * w_;
    });
  }

  bool Observe(const harness::Sample& s, bool train,
               Eigen::Ref<Eigen::VectorXd> predicted) override {
    x_ << s.q, s.qd, s.qdd;
    if (train) {
      if (observed_++ % update_every_ == 0) {
        Regressor(x_);
        rls_->Update(phi_, s.tau);
        rls_->Estimate(w_);
      }
      return false;
    }
    Regressor(x_);
    predicted.noalias() = phi_ * w_;
    return true;
  }

  std::vector<harness::EstimatedQuantity> EstimatedQuantities() const override {
    return {harness::VectorQuantity("weights", eigen_dimensions(), "")};
  }
  void ReadEstimates(Eigen::Ref<Eigen::VectorXd> values) const override {
    if (w_.size() == values.size()) values = w_;
  }

  // the conditions' data, the J eigen-models (none learned when true) and the J weights with
  // their square-root information
  harness::MethodCosts Costs() const override {
    harness::MethodCosts c =
        harness::TrainingDataCosts(TrainingPhases(), ctx_.period_steps, ctx_.dt);
    c.online = true;
    if (params_.models == EigenModelKind::kTrue)
      harness::Privilege(&c, "true dynamics under the conditions");
    c.models = static_cast<long>(eidm_.size());
    for (const learn::SpgpModel& m : eidm_) c.parameters += SpgpStateSize(m);
    const long J = w_.size();
    c.parameters += J + J * (J + 1) / 2;
    return c;
  }

  int warnings() const override { return warnings_; }

  json Diagnostics() const override {
    // no wall times here (a cell's metrics repeat for its configuration and seed): the
    // training's time is the cell's timing.training_wall_s
    json eidm = json::array();
    for (const learn::SpgpModel& m : eidm_) {
      json lml = json::array(), iterations = json::array();
      for (const auto& o : m.out) {
        lml.push_back(o.fit.log_marginal_likelihood);
        iterations.push_back(o.fit.iterations);
      }
      eidm.push_back({{"log_marginal_likelihood", lml}, {"iterations", iterations}});
    }
    json w = json::array();
    for (Eigen::Index m = 0; m < eigen_.weights.rows(); ++m) {
      json row = json::array();
      for (Eigen::Index j = 0; j < eigen_.weights.cols(); ++j) row.push_back(eigen_.weights(m, j));
      w.push_back(std::move(row));
    }
    const Eigen::VectorXd& sv = eigen_.singular_values;
    return json{{"dimensions", eigen_.dimensions()},
                {"explained", eigen_.explained},
                {"singular_values", std::vector<double>(sv.data(), sv.data() + sv.size())},
                {"condition_weights", w},
                {"alignment",
                 {{"candidates", aligned_.candidates},
                  {"contents", aligned_.contents.cols()},
                  {"distance_mean", aligned_.distance.size() ? aligned_.distance.mean() : 0.0},
                  {"distance_max", aligned_.distance.size() ? aligned_.distance.maxCoeff() : 0.0}}},
                {"eigen_models", eidm},
                {"weight_updates", rls_ ? rls_->updates() : 0}};
  }

 private:
  // J, as the harness asks before training: the given J or, when it is chosen from the data,
  // at most the conditions' count (the estimate holds J values once trained)
  int eigen_dimensions() const {
    if (eigen_.dimensions() > 0) return eigen_.dimensions();
    return params_.dimensions > 0 ? params_.dimensions : static_cast<int>(loads_.size());
  }

  // the true torque of each condition at x into the columns of u_
  void TrueTorques(const Eigen::Ref<const Eigen::VectorXd>& x) {
    for (std::size_t m = 0; m < dyn_.size(); ++m) {
      sim::InverseDynamics(arm_, dyn_[m].get(), x.head(n_), x.segment(n_, n_), x.tail(n_), tau_m_);
      u_.col(static_cast<Eigen::Index>(m)) = tau_m_;
    }
  }

  // the eigen-models at x into the columns of phi_ (n x J). Allocation-free.
  void Regressor(const Eigen::Ref<const Eigen::VectorXd>& x) {
    if (params_.models == EigenModelKind::kTrue) {
      // f_j(x) = sum_m Y(m, j) u_m(x): F_basis = Y_J^T U_all, evaluated anywhere
      TrueTorques(x);
      phi_.noalias() = u_ * eigen_.weights;
      return;
    }
    for (std::size_t j = 0; j < eidm_.size(); ++j) {
      learn::Predict(eidm_[j], ws_[j].get(), x, phi_.col(static_cast<Eigen::Index>(j)));
    }
  }

  harness::MethodContext ctx_;
  const sim::ArmModel& arm_;
  int n_;
  PidmParams params_;
  ModelControl control_;
  int stride_, update_every_;
  std::vector<std::vector<sim::Payload>> loads_;
  std::vector<std::string> names_;
  learn::SpgpConfig spgp_config_;
  std::vector<learn::SpgpModel> eidm_;
  std::vector<std::unique_ptr<learn::SpgpWorkspace>> ws_;
  std::vector<std::unique_ptr<sim::DynamicsData>> dyn_;
  estimate::AlignedData aligned_;
  estimate::EigenModels eigen_;
  std::unique_ptr<estimate::SqrtInformationLeastSquares> rls_;
  Eigen::VectorXd x_, w_;
  Eigen::MatrixXd phi_, u_;
  VectorUpTo7d tau_m_;
  long observed_ = 0;
  int warnings_ = 0;
};

class SpgpTestMethod final : public harness::Method {
 public:
  SpgpTestMethod(const harness::MethodContext& ctx, const SpgpTestParams& params)
      : ctx_(ctx),
        n_(ctx.arm->nq),
        params_(params),
        control_(ctx, params.model.controller),
        stride_(SampleStride(ctx, params.model)),
        config_(learn::ParseSpgpConfig(params.model.spgp, "", "spgp")),
        dyn_(*ctx.arm),
        x_(3 * ctx.arm->nq) {
    if (ctx.contexts.empty()) {
      throw std::invalid_argument("spgp-test needs a load schedule with discrete contexts");
    }
    if (params_.model.training_iterations <= 0) {
      params_.model.training_iterations = ctx.training_iterations;
    }
    CheckSamples(ctx, params_.model, stride_, config_);
  }

  // one phase under the test condition: the schedule's last context
  std::vector<harness::TrainingRequest> TrainingPhases() const override {
    harness::TrainingRequest r;
    r.context = static_cast<int>(ctx_.contexts.size()) - 1;
    r.label = ctx_.context_names.empty() ? "test condition" : ctx_.context_names.back();
    r.payloads = ctx_.contexts.back();
    r.iterations = params_.model.training_iterations;
    return {r};
  }

  void Train(const std::vector<harness::TrainingSet>& sets) override {
    const estimate::ConditionData d = Recorded(sets.at(0), n_, stride_);
    model_ = std::make_unique<learn::SpgpModel>(learn::TrainSpgp(config_, d.inputs, d.outputs));
    ws_ = std::make_unique<learn::SpgpWorkspace>(*model_);
    samples_ = d.inputs.cols();
  }

  // privileged, read only while recording with `recording: oracle`
  void SetTruePayloads(const std::vector<sim::Payload>& payloads) override {
    sim::SetPayloads(*ctx_.arm, &dyn_, payloads);
  }

  void Control(const harness::ControlInput& in, harness::ControlOutput* out) override {
    if (!model_) {  // the recording phase
      PdFeedback(ctx_.kp, ctx_.kd, in.gain_scale, in, &out->tau_fb);
      out->tau_ff.setZero(n_);
      if (params_.recording == Recording::kOracle) {
        sim::InverseDynamics(*ctx_.arm, &dyn_, in.q_des, in.qd_des, in.qdd_des, out->tau_ff);
      }
      return;
    }
    warnings_ += control_.Apply(in, out, [this](const Eigen::VectorXd& x, VectorUpTo7d* tau) {
      tau->resize(n_);
      learn::Predict(*model_, ws_.get(), x, *tau);
    });
  }

  bool Observe(const harness::Sample& s, bool train,
               Eigen::Ref<Eigen::VectorXd> predicted) override {
    if (train) return false;
    x_ << s.q, s.qd, s.qdd;
    learn::Predict(*model_, ws_.get(), x_, predicted);
    return true;
  }

  // one period of the test condition itself (privileged: the bound), one SPGP model
  harness::MethodCosts Costs() const override {
    harness::MethodCosts c =
        harness::TrainingDataCosts(TrainingPhases(), ctx_.period_steps, ctx_.dt);
    harness::Privilege(&c, params_.recording == Recording::kOracle
                               ? "data of the test condition, recorded with the true dynamics"
                               : "data of the test condition");
    c.models = model_ ? 1 : 0;
    if (model_) c.parameters = SpgpStateSize(*model_);
    return c;
  }

  int warnings() const override { return warnings_; }

  json Diagnostics() const override {
    json lml = json::array(), iterations = json::array();
    if (model_) {
      for (const auto& o : model_->out) {
        lml.push_back(o.fit.log_marginal_likelihood);
        iterations.push_back(o.fit.iterations);
      }
    }
    return json{
        {"samples", samples_}, {"log_marginal_likelihood", lml}, {"iterations", iterations}};
  }

 private:
  harness::MethodContext ctx_;
  int n_;
  SpgpTestParams params_;
  ModelControl control_;
  int stride_;
  learn::SpgpConfig config_;
  sim::DynamicsData dyn_;
  std::unique_ptr<learn::SpgpModel> model_;
  std::unique_ptr<learn::SpgpWorkspace> ws_;
  Eigen::VectorXd x_;
  long samples_ = 0;
  int warnings_ = 0;
};

template <typename Params>
std::string CheckAll(const json& params) {
  try {
    Params::Parse(params);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return CheckSpgp(params);
}

}  // namespace

harness::MethodInfo PidmMethodInfo() {
  harness::MethodInfo info;
  info.name = "pidm";
  info.description =
      "paper 002: a parametric inverse-dynamics model tau = sum_j w_j f_j(x) from M training "
      "conditions (alignment by k-d tree, eigen-models by SVD learned by SPGP); only the J "
      "weights adapt online (RLS), under computed-torque control";
  info.params = PidmParams::Specs();
  info.check_all = CheckAll<PidmParams>;
  info.make = [](const harness::MethodContext& ctx) {
    return std::make_unique<PidmMethod>(ctx, PidmParams::Parse(ctx.params));
  };
  return info;
}

harness::MethodInfo SpgpTestMethodInfo() {
  harness::MethodInfo info;
  info.name = "spgp-test";
  info.description =
      "paper 002's lower bound: an SPGP inverse model learned from one period of the test "
      "condition (the load schedule's last context) itself, under computed-torque control";
  info.params = SpgpTestParams::Specs();
  info.check_all = CheckAll<SpgpTestParams>;
  info.applicability = [](const json&, const json& load) {
    const std::string discrete = harness::DiscreteContextsApplicability(load);
    if (!discrete.empty()) return discrete;
    if (load.value("type", "") == "random_switch") {
      return std::string(
          "learns one test condition (the load's last context); random switching has several");
    }
    return std::string();
  };
  info.make = [](const harness::MethodContext& ctx) {
    return std::make_unique<SpgpTestMethod>(ctx, SpgpTestParams::Parse(ctx.params));
  };
  return info;
}

}  // namespace adb::methods
