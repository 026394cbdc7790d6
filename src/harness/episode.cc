#include "harness/episode.h"

#include <time.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>

#include "common/config_error.h"
#include "harness/episode_settings.h"
#include "harness/episode_step.h"
#include "harness/load_schedule.h"
#include "harness/metrics.h"
#include "harness/recorders.h"
#include "harness/trajectory.h"
#include "harness/variation.h"
#include "sim/bullet_plant.h"
#include "sim/dynamics.h"
#include "sim/sensors.h"
#include "sim/urdf_loader.h"

namespace adb::harness {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// CPU time of the calling thread [s]: an episode runs on one thread, so this is its cost
// whatever else the machine is doing (wall times on a loaded machine are not).
double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::string ExactText(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g ", v);
  return buf;
}

// The figure-eight is a pure function of the robot, its pose, the eight's geometry (with a
// seed's variation) and dt, and its inverse kinematics costs far more than the rest of a cell's
// set-up (a sweep's parse makes each method once per configuration, every cell of a robot and
// seed has the same trajectory), so each distinct one is solved once per process and copied
// out: the same numbers either way.
Trajectory FigureEight(const RobotSettings& robot, const sim::ArmModel& arm, double dt,
                       const TrajectoryVariation& variation) {
  const Eigen::Vector3d* center = robot.figure_eight_center ? &*robot.figure_eight_center : nullptr;
  const double width = robot.figure_eight_width * variation.eight_width_scale;
  const double height = robot.figure_eight_height * variation.eight_height_scale;
  std::string key = robot.urdf + '\n' + robot.urdf_xml + '\n';
  for (Eigen::Index i = 0; i < robot.q0.size(); ++i) key += ExactText(robot.q0[i]);
  if (center != nullptr) {
    for (int i = 0; i < 3; ++i) key += ExactText((*center)[i]);
  }
  key += ExactText(width) + ExactText(height) + ExactText(variation.eight_phase) +
         ExactText(robot.period) + ExactText(dt);
  static std::mutex mutex;
  static std::map<std::string, std::shared_ptr<const Trajectory>> solved;
  {
    const std::lock_guard<std::mutex> lock(mutex);
    const auto it = solved.find(key);
    if (it != solved.end()) return *it->second;
  }
  auto t = std::make_shared<const Trajectory>(Trajectory::FigureEight(
      arm, robot.q0, center, width, height, robot.period, dt, variation.eight_phase));
  const std::lock_guard<std::mutex> lock(mutex);
  if (solved.size() >= 16) solved.clear();  // a bound on the memory kept (about 1 MB each)
  solved.emplace(std::move(key), t);
  return *t;
}

// The robot's trajectory under a seed's variation draws.
Trajectory BuildTrajectory(const RobotSettings& robot, const sim::ArmModel& arm, double dt,
                           const TrajectoryVariation& variation) {
  if (robot.trajectory == TrajectoryKind::kFigureEight)
    return FigureEight(robot, arm, dt, variation);
  const Eigen::VectorXd amplitude = robot.amplitude.cwiseProduct(variation.amplitude_scale);
  return Trajectory::JointSines(robot.q0, amplitude, robot.period, dt, &variation.phase);
}

// Everything the stages share: built once, in this order.
struct Episode {
  explicit Episode(EpisodeConfig c)
      : config(std::move(c)),
        arm(sim::ParseArmModel(config.robot.urdf_xml, config.robot.urdf)),
        variation(config.episode.variation, arm.nq, config.seed),
        trajectory(BuildTrajectory(config.robot, arm, config.episode.dt, variation.trajectory())),
        schedule(config.load.canonical, arm, config.seed),
        dyn(arm) {}

  long period_steps() const { return trajectory.period_steps(); }
  long test_steps() const { return static_cast<long>(config.episode.iterations) * period_steps(); }

  const EpisodeConfig config;
  const sim::ArmModel arm;
  Variation variation;  // the seed's draws: trajectory, start states
  const Trajectory trajectory;
  LoadSchedule schedule;  // the test episode's true load
  sim::DynamicsData dyn;  // nominal arm: torque scale, task-space error
  std::unique_ptr<Method> method;
  std::vector<TrainingRequest> requests;  // the method's training phases
  std::unique_ptr<sim::BulletPlant> plant;
  std::unique_ptr<sim::SensorState> sensors;
  std::unique_ptr<EpisodeStep> step;
};

// What the method may know about the episode: gains, scales of its inputs, the contexts.
MethodContext MakeMethodContext(Episode* ep) {
  const EpisodeConfig& cfg = ep->config;
  const int n = ep->arm.nq;
  const double dt = cfg.episode.dt;
  MethodContext ctx;
  ctx.arm = &ep->arm;
  ctx.params = cfg.method.params;
  ctx.kp = cfg.robot.kp;
  ctx.kd = cfg.robot.kd;
  ctx.dt = dt;
  ctx.seed = cfg.seed;
  ctx.natural_frequency = cfg.robot.natural_frequency;
  ctx.damping_ratio = cfg.robot.damping_ratio;
  ctx.state_scale = ep->trajectory.StateScale();
  {
    // a measured input varies by at least its sensor noise: floor each scale at three standard
    // deviations of it (the acceleration's noise after differentiation and the low-pass)
    const sim::SensorConfig& noise = cfg.noise.sensors;
    const double sq = noise.q_std, sqd = noise.qd_std;
    const double sqdd = sim::AccelerationNoiseStd(noise, dt);
    for (int i = 0; i < n; ++i) {
      ctx.state_scale[i] = std::max(ctx.state_scale[i], 3.0 * sq);
      ctx.state_scale[n + i] = std::max(ctx.state_scale[n + i], 3.0 * sqd);
      ctx.state_scale[2 * n + i] = std::max(ctx.state_scale[2 * n + i], 3.0 * sqdd);
    }
  }
  {
    // torque scale: spread of the nominal rigid-body torque along the trajectory
    const long period_steps = ep->period_steps();
    Eigen::VectorXd q(n), qd(n), qdd(n), tau(n);
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(n), sum2 = Eigen::VectorXd::Zero(n);
    const long stride = std::max<long>(1, period_steps / 200);
    long count = 0;
    for (long k = 0; k < period_steps; k += stride, ++count) {
      ep->trajectory.At(k, q, qd, qdd);
      sim::InverseDynamics(ep->arm, &ep->dyn, q, qd, qdd, tau);
      sum += tau;
      sum2.array() += tau.array().square();
    }
    ctx.torque_scale =
        ((sum2 / count).array() - (sum / count).array().square()).max(0.0).sqrt().max(1e-3);
  }
  for (int c = 0; c < ep->schedule.num_contexts(); ++c) {
    ctx.contexts.push_back(ep->schedule.context_payloads(c));
    ctx.context_names.push_back(ep->schedule.context_name(c));
  }
  ctx.training_iterations = cfg.episode.training_iterations;
  ctx.episode_steps = ep->test_steps();
  ctx.period_steps = ep->period_steps();
  {
    const long period_steps = ep->period_steps();
    const long stride = std::max<long>(1, (period_steps + 499) / 500);
    const long samples = (period_steps + stride - 1) / stride;
    ctx.desired_states.resize(3 * n, samples);
    for (long k = 0; k < samples; ++k) {
      auto col = ctx.desired_states.col(k);
      ep->trajectory.At(k * stride, col.segment(0, n), col.segment(n, n), col.segment(2 * n, n));
    }
  }
  return ctx;
}

// The method, and the training phases it asks for.
void MakeMethod(const MethodRegistry& registry, Episode* ep) {
  const std::string& name = ep->config.method.name;
  const MethodInfo* info = registry.Find(name);
  if (info == nullptr) throw std::invalid_argument("unknown method '" + name + "'");
  ep->method = info->make(MakeMethodContext(ep));
  ep->requests = ep->method->TrainingPhases();
  // the training phases' recordings fit in memory: their periods come from the method's
  // training_iterations when it has one, else from the episode's
  const double period_steps = ep->config.robot.period / ep->config.episode.dt;
  double steps = 0.0;
  for (const TrainingRequest& r : ep->requests) steps += r.iterations * period_steps;
  const nlohmann::json& params = ep->config.method.params;
  std::string field = "episode.training_iterations";
  for (const char* key : {"training_iterations", "collect_iterations"}) {
    if (params.contains(key) && params.at(key).is_number_integer() &&
        params.at(key).get<long long>() > 0) {
      field = std::string("method.params.") + key;
      break;
    }
  }
  CheckSteps(steps, steps * kTrainingBytesPerStep,
             "the method's " + std::to_string(ep->requests.size()) + " training phase(s)",
             period_steps, "", field);
}

// The plant (with a payload slot on every link any phase loads), the sensors, the step loop.
void BuildPlant(Episode* ep) {
  const EpisodeConfig& cfg = ep->config;
  sim::PlantOptions plant_options;
  plant_options.dt = cfg.episode.dt;
  plant_options.rk4 = cfg.episode.rk4;
  plant_options.payload_links = ep->schedule.links();
  for (const TrainingRequest& r : ep->requests) {
    for (const sim::Payload& p : r.payloads) plant_options.payload_links.push_back(p.link);
  }
  if (plant_options.payload_links.empty()) plant_options.payload_links.push_back(ep->arm.nq - 1);
  ep->plant = std::make_unique<sim::BulletPlant>(ep->arm, plant_options);
  ep->sensors = std::make_unique<sim::SensorState>(cfg.noise.sensors, ep->arm.nq, cfg.seed);
  ep->step = std::make_unique<EpisodeStep>(ep->arm, ep->trajectory, ep->plant.get(),
                                           ep->sensors.get(), ep->method.get(), cfg.episode.dt,
                                           cfg.episode.divergence_velocity_factor);
}

// ---------------------------------------------------------------------------------------------
// training phases

struct TrainingResult {
  std::vector<TrainingSet> sets;
  std::vector<int> separation_truth;  // true context of every unlabeled training sample
  double wall_s = 0.0;
  double cpu_end = 0.0;  // the thread's CPU time once the method is trained [s]
  bool diverged = false;
  std::string why;
};

// Records a training phase's samples (and, unlabeled, their true contexts).
class TrainingObserver final : public StepObserver {
 public:
  TrainingObserver(TrainingSet* set, std::vector<int>* truth, const LoadSchedule* schedule,
                   Method* online, int phase)
      : set_(*set), truth_(truth), schedule_(schedule), online_(online), phase_(phase) {}
  void Observe(const StepState& s) override {
    if (s.has_sample) {
      set_.samples.push_back(*s.sample);
      if (online_ != nullptr) online_->ObserveTraining(phase_, *s.sample);
      if (truth_ != nullptr) truth_->push_back(prev_context_);
    }
    if (schedule_ != nullptr) prev_context_ = schedule_->context();
  }

 private:
  TrainingSet& set_;
  std::vector<int>* truth_;
  const LoadSchedule* schedule_;
  Method* online_;  // the method, when the phase learns online
  int phase_;
  int prev_context_ = -1;
};

// PD control under each requested payload (or, unlabeled, under a draw of the cell's own
// schedule), samples recorded; then the method trains on them.
TrainingResult RunTrainingPhases(Episode* ep) {
  const auto t_train = Clock::now();
  const double dt = ep->config.episode.dt;
  const long period_steps = ep->period_steps();
  TrainingResult training;
  Eigen::VectorXd q_offset, qd_offset;
  for (std::size_t r = 0; r < ep->requests.size() && !training.diverged; ++r) {
    const TrainingRequest& request = ep->requests[r];
    TrainingSet set;
    set.request = request;
    const bool unlabeled = request.unlabeled_schedule;
    std::optional<LoadSchedule> phase_schedule;
    if (unlabeled) {
      const std::string stream = "unlabeled_training_" + std::to_string(r);
      phase_schedule.emplace(ep->config.load.canonical, ep->arm,
                             DeriveSeed(ep->config.seed, stream));
    } else {
      ep->step->SetPayloads(request.payloads);
    }
    ep->variation.NextTrainingStart(&q_offset, &qd_offset);
    ep->step->Reset(q_offset, qd_offset);
    const long steps = request.iterations * period_steps;
    set.samples.reserve(static_cast<std::size_t>(std::max<long>(0, steps - 1)));
    if (unlabeled) training.separation_truth.reserve(training.separation_truth.size() + steps);
    TrainingObserver observer(&set, unlabeled ? &training.separation_truth : nullptr,
                              unlabeled ? &*phase_schedule : nullptr,
                              request.online ? ep->method.get() : nullptr, static_cast<int>(r));
    for (long k = 0; k < steps; ++k) {
      if (unlabeled && phase_schedule->Advance(k * dt, dt)) {
        ep->step->SetPayloads(phase_schedule->payloads());
      }
      const int iteration = static_cast<int>(k / period_steps);
      const bool feedforward = request.online && iteration >= request.pd_iterations;
      const StepCommand command{iteration, 1.0, feedforward,
                                request.online ? static_cast<int>(r) : -1};
      if (!ep->step->Run(k, command, &observer, &training.why)) {
        training.diverged = true;
        break;
      }
    }
    training.sets.push_back(std::move(set));
  }
  training.wall_s = Seconds(t_train, Clock::now());
  if (!training.diverged && !ep->requests.empty()) ep->method->Train(training.sets);
  training.cpu_end = ThreadCpuSeconds();
  return training;
}

// ---------------------------------------------------------------------------------------------
// the test episode

// The recorders of the test episode, in the order they see each step.
struct Recorders {
  std::vector<std::unique_ptr<EpisodeRecorder>> list;
  SnapshotRecorder* snapshots = nullptr;  // in `list`, when the cell's snapshots are taken
};

Recorders MakeRecorders(const Episode& ep, const RunOptions& options,
                        std::vector<int> separation_truth) {
  const int n = ep.arm.nq;
  Recorders r;
  r.list.push_back(std::make_unique<IterationRecorder>(n, ep.period_steps()));
  r.list.push_back(
      std::make_unique<SeriesRecorder>(n, ep.trajectory.has_task_path(), ep.config.episode.dt));
  r.list.push_back(std::make_unique<AdaptationRecorder>(ep.config.episode, n, ep.period_steps(),
                                                        ep.test_steps()));
  r.list.push_back(std::make_unique<ContextRecorder>(ep.schedule, *ep.method,
                                                     std::move(separation_truth), ep.test_steps()));
  // continuous estimates, the load parameters scored after one trajectory period
  r.list.push_back(std::make_unique<EstimateRecorder>(ep.arm, *ep.method, ep.test_steps(),
                                                      ep.period_steps() * ep.config.episode.dt));
  if (options.render && options.snapshots != nullptr && options.write_snapshots) {
    auto s = std::make_unique<SnapshotRecorder>(
        *options.snapshots, ep.arm, ep.trajectory, ep.config.episode.dt,
        static_cast<long>(ep.config.episode.pd_iterations) * ep.period_steps());
    r.snapshots = s.get();
    r.list.push_back(std::move(s));
  }
  return r;
}

// Shows each test step's sample to the method (every second one held out for the nMSE), then
// hands the step to the recorders.
class TestObserver final : public StepObserver {
 public:
  TestObserver(Episode* ep, Recorders* recorders)
      : ep_(*ep),
        recorders_(*recorders),
        pred_(ep->arm.nq),
        err_(ep->arm.nq),
        series_every_(std::max<long>(1, ep->test_steps() / ep->config.episode.series_points)) {
    record_.method = ep->method.get();
    record_.schedule = &ep->schedule;
    record_.prediction = &pred_;
    record_.joint_error = &err_;
  }

  // the load events before the next step
  void SetLoadEvents(bool changed, bool switched) {
    record_.load_changed = changed;
    record_.load_switched = switched;
  }

  void Observe(const StepState& s) override {
    record_.step = &s;
    record_.held_out = false;
    record_.predicted = false;
    if (s.has_sample) {
      // measured torque for the learner; the true applied torque is the nMSE target
      record_.held_out = (s.k % 2) == 1;
      record_.predicted = ep_.method->Observe(*s.sample, !record_.held_out, pred_);
      record_.sample_context = prev_context_;
    }
    prev_context_ = ep_.schedule.context();
    err_ = *s.q - *s.q_des;
    record_.task_error = -1.0;
    if (ep_.trajectory.has_task_path()) {
      record_.task_error =
          (sim::EndEffectorPose(ep_.arm, &ep_.dyn, *s.q).translation() - ep_.trajectory.TaskAt(s.k))
              .norm();
    }
    record_.series_point = s.k % series_every_ == 0;
    for (const auto& r : recorders_.list) r->OnStep(record_);
  }

  void Completed() {
    for (const auto& r : recorders_.list) r->OnStepCompleted(record_);
  }

 private:
  Episode& ep_;
  Recorders& recorders_;
  Eigen::VectorXd pred_, err_;
  long series_every_;
  int prev_context_ = -1;
  StepRecord record_;
};

struct TestResult {
  long steps_run = 0;
  double diverged_at = -1.0;  // [s]; negative: it did not
  std::string why;
  double wall_s = 0.0;
  double cpu_s = 0.0;
};

// The test episode under the cell's load schedule and the gain schedule.
TestResult RunTestEpisode(Episode* ep, Recorders* recorders) {
  const auto t_test = Clock::now();
  const double cpu_test = ThreadCpuSeconds();
  const EpisodeSettings& settings = ep->config.episode;
  const double dt = settings.dt;
  const long period_steps = ep->period_steps();
  const long total_steps = ep->test_steps();
  TestObserver observer(ep, recorders);
  ep->step->Reset(ep->variation.test_q_offset(), ep->variation.test_qd_offset());
  TestResult test;
  test.steps_run = total_steps;
  bool loaded = false;
  for (long k = 0; k < total_steps; ++k) {
    const double t = k * dt;
    const int iteration = static_cast<int>(k / period_steps);
    bool changed = false, switched = false;
    if (ep->schedule.Advance(t, dt)) {
      ep->step->SetPayloads(ep->schedule.payloads());
      changed = true;
      switched = ep->schedule.switches() && loaded;
      loaded = true;
    }
    observer.SetLoadEvents(changed, switched);
    const StepCommand command{iteration, settings.GainScale(iteration),
                              iteration >= settings.pd_iterations};
    if (!ep->step->Run(k, command, &observer, &test.why)) {
      test.diverged_at = t + dt;
      test.steps_run = k + 1;
      break;
    }
    observer.Completed();
  }
  test.wall_s = Seconds(t_test, Clock::now());
  test.cpu_s = ThreadCpuSeconds() - cpu_test;
  return test;
}

// ---------------------------------------------------------------------------------------------
// the outcome

CellOutcome TrainingDivergedOutcome(const TrainingResult& training, double wall_s, double cpu_s) {
  CellOutcome outcome;
  outcome.status = CellStatus::kDiverged;
  outcome.error = "training phase: " + training.why;
  outcome.metrics = {{"summary", SummaryScalars(json::array(), json::array())},
                     {"per_iteration", json::array()},
                     {"segments", json::array()},
                     {"diverged_at", nullptr},
                     {"diverged_phase", "training"}};
  outcome.timing = {{"wall_s", wall_s}, {"training_wall_s", training.wall_s}, {"cpu_s", cpu_s}};
  return outcome;
}

// The recorders' parts, the summary scalars over them, the method's figures.
CellOutcome AssembleOutcome(const Episode& ep, const TestResult& test, Recorders* recorders) {
  CellOutcome outcome;
  EpisodeEnd end;
  end.steps_run = test.steps_run;
  end.diverged = test.diverged_at >= 0;
  end.q = &ep.plant->q();
  end.offline = ep.method->OfflineContextEstimates();
  end.offline_estimates = ep.method->OfflineEstimates();
  outcome.metrics["summary"] = json::object();
  for (const auto& r : recorders->list) r->Finish(end, &outcome);
  json summary = SummaryScalars(outcome.metrics["per_iteration"], outcome.metrics["segments"]);
  for (const auto& [key, value] : outcome.metrics["summary"].items()) summary[key] = value;
  outcome.metrics["summary"] = std::move(summary);
  outcome.metrics["saturated_steps"] = ep.step->saturated_steps();
  outcome.metrics["method"] = ep.method->Diagnostics();
  outcome.metrics["diverged_at"] = end.diverged ? json(test.diverged_at) : json(nullptr);
  if (end.diverged) {
    outcome.status = CellStatus::kDiverged;
    outcome.error = test.why;
  }
  return outcome;
}

// What the method needed and keeps, with the CPU time of its training (the cell's set-up, the
// training phases and Train) and of the test episode (simulation, sensors and method).
json CostsJson(const Method& method, double training_cpu_s, const TestResult* test) {
  json costs = ToJson(method.Costs());
  const long steps = test != nullptr ? test->steps_run : 0;
  const double test_s = test != nullptr ? test->cpu_s : 0.0;
  costs["cpu"] = {
      {"training_s", training_cpu_s},
      {"test_s", test_s},
      {"test_steps", steps},
      {"test_per_step_us", steps > 0 ? 1e6 * test_s / static_cast<double>(steps) : 0.0}};
  return costs;
}

// The captured frames drawn by the writer (not part of the episode's cost).
void DrawSnapshots(const CellSpec& cell, const Episode& ep, const RunOptions& options,
                   const Recorders& recorders, CellOutcome* outcome) {
  if (recorders.snapshots == nullptr || recorders.snapshots->frames().empty()) return;
  SnapshotFiles files = options.write_snapshots(cell, ep.arm, recorders.snapshots->frames());
  outcome->snapshots = std::move(files.snapshots);
  outcome->filmstrip = files.filmstrip;
  outcome->timing["render_wall_s"] = files.wall_s;
}

}  // namespace

struct CellMethod::State {
  explicit State(const nlohmann::json& config) : ep(ParseEpisodeConfig(config, "", "")) {}
  Episode ep;
};

CellMethod::CellMethod(const nlohmann::json& config, const MethodRegistry& registry)
    : state_(std::make_unique<State>(config)) {
  MakeMethod(registry, &state_->ep);
}
CellMethod::~CellMethod() = default;
Method& CellMethod::method() { return *state_->ep.method; }
const sim::ArmModel& CellMethod::arm() const { return state_->ep.arm; }
const Trajectory& CellMethod::trajectory() const { return state_->ep.trajectory; }
const std::vector<TrainingRequest>& CellMethod::training_phases() const {
  return state_->ep.requests;
}

void CheckTrajectory(const nlohmann::json& config, const std::string& file) {
  const EpisodeConfig c = ParseEpisodeConfig(config, file, "");
  const RobotSettings& robot = c.robot;
  const bool eight = robot.trajectory == TrajectoryKind::kFigureEight;
  const std::string field = eight ? "robot.figure_eight" : "robot.amplitude";
  const sim::ArmModel arm = sim::ParseArmModel(robot.urdf_xml, robot.urdf);
  // the largest trajectory the declared variation allows, as the episode builds it (a
  // figure-eight out of reach throws); any seed's lies within it, its start within
  // +-initial_q of it
  const VariationSettings& variation = c.episode.variation;
  Trajectory t;
  try {
    t = BuildTrajectory(robot, arm, c.episode.dt, Variation::WorstCase(variation, arm.nq));
  } catch (const ConfigError&) {
    throw;
  } catch (const std::exception& e) {
    throw ConfigError(file, field, e.what());
  }
  // every joint stays within its position limits over the period
  char varied[200] = "";
  if (!variation.off()) {
    std::snprintf(varied, sizeof varied,
                  " with episode.variation's largest draws (amplitude x %.4g, start +-%.4g rad)",
                  1.0 + variation.amplitude, variation.initial_q);
  }
  for (int i = 0; i < arm.nq; ++i) {
    const sim::JointModel& joint = arm.joints[i];
    const double lo = t.q_table().row(i).minCoeff() - variation.initial_q;
    const double hi = t.q_table().row(i).maxCoeff() + variation.initial_q;
    constexpr double kSlack = 1e-9;  // [rad]
    if (lo >= joint.lower - kSlack && hi <= joint.upper + kSlack) continue;
    char range[160];
    std::snprintf(range, sizeof range, "[%.4g, %.4g] rad, beyond its limits [%.4g, %.4g]", lo, hi,
                  joint.lower, joint.upper);
    throw ConfigError(
        file, field,
        "the trajectory of robot '" + robot.name + "' takes joint " + std::to_string(i) + " ('" +
            joint.name + "') over " + range + " of " + robot.urdf + varied + " (choose a smaller " +
            (eight ? "figure_eight.size" : "amplitude") +
            (variation.off() ? "" : ", a smaller episode.variation") + " or another q0)");
  }
}

void ProbeMethod(const nlohmann::json& config, const std::string& file,
                 const MethodRegistry& registry) {
  Episode ep(ParseEpisodeConfig(config, file, ""));
  try {
    MakeMethod(registry, &ep);
  } catch (const ConfigError&) {
    throw;
  } catch (const std::invalid_argument& e) {
    throw ConfigError(file, "method.params",
                      std::string(e.what()) + " (robot " + ep.config.robot.name + ")");
  }
}

CellOutcome RunEpisode(const CellSpec& cell, const MethodRegistry& registry,
                       const RunOptions& options) {
  const auto t_start = Clock::now();
  const double cpu_start = ThreadCpuSeconds();
  // read the typed configuration; build the robot, its trajectory and its load schedule
  Episode ep(ParseEpisodeConfig(cell.config, "", ""));
  // make the method from what it may know of the episode
  MakeMethod(registry, &ep);
  // build the plant, the sensors and the step loop
  BuildPlant(&ep);
  // run the training phases the method asks for, then train it
  const TrainingResult training = RunTrainingPhases(&ep);
  if (training.diverged) {
    CellOutcome outcome = TrainingDivergedOutcome(training, Seconds(t_start, Clock::now()),
                                                  ThreadCpuSeconds() - cpu_start);
    outcome.costs = CostsJson(*ep.method, training.cpu_end - cpu_start, nullptr);
    return outcome;
  }
  // run the test episode under its recorders
  Recorders recorders = MakeRecorders(ep, options, training.separation_truth);
  const TestResult test = RunTestEpisode(&ep, &recorders);
  // assemble the outcome from the recorders
  CellOutcome outcome = AssembleOutcome(ep, test, &recorders);
  const double sim_s = ep.plant->time();
  outcome.timing = {{"wall_s", Seconds(t_start, Clock::now())},
                    {"training_wall_s", training.wall_s},
                    {"test_wall_s", test.wall_s},
                    {"sim_s", sim_s},
                    {"sim_per_wall", test.wall_s > 0 ? sim_s / test.wall_s : 0.0},
                    {"cpu_s", ThreadCpuSeconds() - cpu_start}};
  outcome.costs = CostsJson(*ep.method, training.cpu_end - cpu_start, &test);
  // draw the snapshots
  DrawSnapshots(cell, ep, options, recorders, &outcome);
  return outcome;
}

}  // namespace adb::harness
