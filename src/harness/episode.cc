#include "harness/episode.h"

#include <time.h>

#include <chrono>
#include <cmath>
#include <sstream>

#include "common/check.h"
#include "harness/episode_config.h"
#include "harness/load_schedule.h"
#include "harness/metrics.h"
#include "harness/trajectory.h"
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

Eigen::VectorXd ToVector(const json& j) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(j.size()));
  for (std::size_t i = 0; i < j.size(); ++i) v[static_cast<Eigen::Index>(i)] = j[i].get<double>();
  return v;
}

Trajectory BuildTrajectory(const json& robot, const sim::ArmModel& arm, double dt) {
  const Eigen::VectorXd q0 = ToVector(robot.at("q0"));
  const double period = robot.at("period").get<double>();
  if (robot.at("trajectory") == "figure_eight") {
    const json& f = robot.at("figure_eight");
    Eigen::Vector3d c;
    const Eigen::Vector3d* center = nullptr;
    if (!f.at("center").is_null()) {
      c = ToVector(f["center"]);
      center = &c;
    }
    return Trajectory::FigureEight(arm, q0, center, f.at("size")[0].get<double>(),
                                   f.at("size")[1].get<double>(), period, dt);
  }
  return Trajectory::JointSines(q0, ToVector(robot.at("amplitude")), period, dt);
}

// the gain scale of an iteration: 1 during the PD iterations, then lowered linearly
double GainScale(int iteration, int pd_iterations, int iterations, double final_scale) {
  if (iteration < pd_iterations || iterations - 1 <= pd_iterations) {
    return iteration < pd_iterations ? 1.0 : final_scale;
  }
  const double f = static_cast<double>(iteration - pd_iterations) / (iterations - 1 - pd_iterations);
  return 1.0 + f * (final_scale - 1.0);
}

// decimated time series for the report, struct-of-arrays by joint
class SeriesRecorder {
 public:
  SeriesRecorder(int nq, bool task, double dt) : nq_(nq), task_(task), dt_(dt) {
    for (auto* v : {&q_, &q_des_, &ff_, &fb_}) v->assign(nq, {});
  }
  void Add(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& q_des, const Eigen::VectorXd& ff,
           const Eigen::VectorXd& fb, double err, double task_err, double mass, int context,
           const Estimates& est) {
    t_.push_back(t);
    for (int i = 0; i < nq_; ++i) {
      q_[i].push_back(q[i]);
      q_des_[i].push_back(q_des[i]);
      ff_[i].push_back(ff[i]);
      fb_[i].push_back(fb[i]);
    }
    err_.push_back(err);
    if (task_) task_err_.push_back(task_err);
    mass_.push_back(mass);
    context_.push_back(context);
    est_context_.push_back(est.context);
    if (!est.load.empty()) est_load_.push_back(est.load);
    if (!est.posterior.empty()) posterior_.push_back(est.posterior);
    step_.push_back(std::lround(t / dt_));
  }
  // offline estimates at the recorded points: the estimate of the sample completed at step k
  // is entry k - 1 (the first step completes none)
  void AddOffline(const std::vector<OfflineContextEstimate>& offline) {
    for (const OfflineContextEstimate& o : offline) {
      std::vector<int> v;
      for (const long k : step_) {
        v.push_back(k >= 1 && k - 1 < static_cast<long>(o.context.size()) ? o.context[k - 1] : -1);
      }
      offline_.emplace_back(o.name + "_context", v);
    }
  }
  json ToJson() const {
    json s = {{"t", t_}, {"q", q_}, {"q_des", q_des_}, {"tau_ff", ff_}, {"tau_fb", fb_},
              {"tracking_error_rms", err_}, {"payload_mass", mass_}, {"context", context_}};
    if (task_) s["task_space_error"] = task_err_;
    bool any_est = false;
    for (const int c : est_context_) any_est |= c >= 0;
    if (any_est) s["estimated_context"] = est_context_;
    if (!est_load_.empty()) s["estimated_load"] = est_load_;
    if (!posterior_.empty() && posterior_.size() == t_.size()) s["posterior"] = posterior_;
    for (const auto& [name, v] : offline_) s[name] = v;
    return s;
  }

 private:
  int nq_;
  bool task_;
  std::vector<double> t_, err_, task_err_, mass_;
  std::vector<int> context_, est_context_;
  std::vector<std::vector<double>> q_, q_des_, ff_, fb_, est_load_, posterior_;
  std::vector<long> step_;
  std::vector<std::pair<std::string, std::vector<int>>> offline_;
  double dt_;
};

struct TrainingResult {
  std::vector<TrainingSet> sets;
  double wall_s = 0.0;
  bool diverged = false;
  std::string why;
};

}  // namespace

CellOutcome RunEpisode(const CellSpec& cell, const MethodRegistry& registry,
                       const RunOptions& options) {
  const auto t_start = Clock::now();
  const double cpu_start = ThreadCpuSeconds();
  const json& cfg = cell.config;
  const json& robot = cfg.at("robot");
  const json& ep = cfg.at("episode");
  const json& noise = cfg.at("noise");
  const std::uint64_t seed = cfg.at("seed").get<std::uint64_t>();
  const double dt = ep.at("dt").get<double>();
  const int iterations = ep.at("iterations").get<int>();
  const int pd_iterations = ep.at("pd_iterations").get<int>();
  const double final_gain_scale = ep.at("final_gain_scale").get<double>();
  const double vel_factor = ep.at("divergence_velocity_factor").get<double>();

  // the robot, its trajectory and its load schedule
  const sim::ArmModel arm = RobotModel(robot);
  const int n = arm.nq;
  const Trajectory traj = BuildTrajectory(robot, arm, dt);
  const long period_steps = traj.period_steps();
  LoadSchedule schedule(cfg.at("load"), arm, seed);
  sim::DynamicsData dyn(arm);  // nominal arm: torque scale, task-space error

  // the method
  const std::string method_name = cfg.at("method").at("name").get<std::string>();
  const MethodInfo* info = registry.Find(method_name);
  if (info == nullptr) throw std::invalid_argument("unknown method '" + method_name + "'");
  MethodContext ctx;
  ctx.arm = &arm;
  ctx.params = cfg.at("method").at("params");
  ctx.kp = ToVector(robot.at("kp"));
  ctx.kd = ToVector(robot.at("kd"));
  ctx.dt = dt;
  ctx.seed = seed;
  ctx.natural_frequency = robot.at("natural_frequency").get<double>();
  ctx.damping_ratio = robot.at("damping_ratio").get<double>();
  ctx.state_scale = traj.StateScale();
  {
    // a measured input varies by at least its sensor noise: floor each scale at three standard
    // deviations of it (the acceleration's noise after differentiation and the low-pass)
    const double sq = noise.at("q").get<double>(), sqd = noise.at("qd").get<double>();
    const double fc = noise.at("qdd_cutoff_hz").get<double>();
    const double alpha = fc > 0.0 ? dt / (dt + 1.0 / (2.0 * 3.141592653589793 * fc)) : 1.0;
    const double sqdd = std::sqrt(2.0) * sqd / dt * std::sqrt(alpha / (2.0 - alpha));
    for (int i = 0; i < n; ++i) {
      ctx.state_scale[i] = std::max(ctx.state_scale[i], 3.0 * sq);
      ctx.state_scale[n + i] = std::max(ctx.state_scale[n + i], 3.0 * sqd);
      ctx.state_scale[2 * n + i] = std::max(ctx.state_scale[2 * n + i], 3.0 * sqdd);
    }
  }
  {
    // torque scale: spread of the nominal rigid-body torque along the trajectory
    Eigen::VectorXd q(n), qd(n), qdd(n), tau(n), sum = Eigen::VectorXd::Zero(n), sum2 = Eigen::VectorXd::Zero(n);
    const long stride = std::max<long>(1, period_steps / 200);
    long count = 0;
    for (long k = 0; k < period_steps; k += stride, ++count) {
      traj.At(k, q, qd, qdd);
      sim::InverseDynamics(arm, &dyn, q, qd, qdd, tau);
      sum += tau;
      sum2.array() += tau.array().square();
    }
    ctx.torque_scale = ((sum2 / count).array() - (sum / count).array().square()).max(0.0).sqrt().max(1e-3);
  }
  for (int c = 0; c < schedule.num_contexts(); ++c) {
    ctx.contexts.push_back(schedule.context_payloads(c));
    ctx.context_names.push_back(schedule.context_name(c));
  }
  ctx.training_iterations = ep.at("training_iterations").get<int>();
  ctx.episode_steps = static_cast<long>(iterations) * period_steps;
  std::unique_ptr<Method> method = info->make(ctx);

  // the plant and the sensors
  sim::PlantOptions plant_options;
  plant_options.dt = dt;
  plant_options.rk4 = ep.at("rk4").get<bool>();
  const std::vector<TrainingRequest> requests = method->TrainingPhases();
  plant_options.payload_links = schedule.links();
  for (const TrainingRequest& r : requests) {
    for (const sim::Payload& p : r.payloads) plant_options.payload_links.push_back(p.link);
  }
  if (plant_options.payload_links.empty()) plant_options.payload_links.push_back(n - 1);
  sim::BulletPlant plant(arm, plant_options);
  sim::SensorConfig sensor_config{noise.at("q").get<double>(), noise.at("qd").get<double>(),
                                  noise.at("tau").get<double>(), noise.at("qdd_cutoff_hz").get<double>()};
  sim::SensorState sensors(sensor_config, n, seed);

  Eigen::VectorXd q_des(n), qd_des(n), qdd_des(n), tau(n), tau_prev(n), pred(n), err(n);
  Eigen::VectorXd vel_limit(n);
  for (int i = 0; i < n; ++i) vel_limit[i] = vel_factor * arm.joints[i].velocity_limit;
  Eigen::VectorXd effort(n);
  for (int i = 0; i < n; ++i) effort[i] = arm.joints[i].effort_limit;

  ControlInput in;
  ControlOutput out;
  sim::Measurement m, prev_m;
  CellOutcome outcome;
  long saturated_steps = 0;

  // a divergence check after each step: non-finite state or joint speed far beyond the limits
  auto diverged = [&](std::string* why) {
    if (!plant.healthy()) {
      *why = "non-finite simulation state";
      return true;
    }
    for (int i = 0; i < n; ++i) {
      if (std::abs(plant.qd()[i]) > vel_limit[i]) {
        std::ostringstream os;
        os << "joint " << (i + 1) << " velocity " << plant.qd()[i] << " rad/s exceeds "
           << vel_factor << " x its limit";
        *why = os.str();
        return true;
      }
    }
    if (method->warnings() > 0) {
      *why = "the method reported " + std::to_string(method->warnings()) + " numerical warnings";
      return true;
    }
    return false;
  };

  // one control step shared by training and test phases; returns the applied torque in `tau`
  auto control_step = [&](long step, double t, int iteration, double gain_scale, bool ff_enabled) {
    traj.At(step, q_des, qd_des, qdd_des);
    sensors.Measure(plant.q(), plant.qd(), tau_prev, dt, &m);
    in.t = t;
    in.iteration = iteration;
    in.q = m.q;
    in.qd = m.qd;
    in.qdd = m.qdd;
    in.q_des = q_des;
    in.qd_des = qd_des;
    in.qdd_des = qdd_des;
    in.gain_scale = gain_scale;
    in.feedforward_enabled = ff_enabled;
    out.tau_ff.setZero(n);
    out.tau_fb.setZero(n);
    method->Control(in, &out);
    tau = out.tau_ff + out.tau_fb;
    // actuators saturate at their effort limits
    bool sat = false;
    for (int i = 0; i < n; ++i) {
      if (std::abs(tau[i]) > effort[i]) {
        tau[i] = std::copysign(effort[i], tau[i]);
        sat = true;
      }
    }
    saturated_steps += sat ? 1 : 0;
  };

  // labeled training phases: PD control under each requested payload, samples recorded
  const auto t_train = Clock::now();
  TrainingResult training;
  std::vector<int> separation_truth;  // true context of every unlabeled training sample
  for (std::size_t r = 0; r < requests.size() && !training.diverged; ++r) {
    TrainingSet set;
    set.request = requests[r];
    // an unlabeled phase runs the cell's schedule with a draw of its own
    const bool unlabeled = requests[r].unlabeled_schedule;
    LoadSchedule phase_schedule(cfg.at("load"), arm, DeriveSeed(seed, "unlabeled_training_" + std::to_string(r)));
    if (!unlabeled) {
      plant.SetPayloads(requests[r].payloads);
      method->SetTruePayloads(requests[r].payloads);
    }
    traj.At(0, q_des, qd_des, qdd_des);
    plant.Reset(q_des, qd_des);
    sensors.Reset();
    tau_prev.setZero();
    const long steps = requests[r].iterations * period_steps;
    int prev_context = -1;
    for (long k = 0; k < steps; ++k) {
      if (unlabeled && phase_schedule.Advance(k * dt, dt)) {
        plant.SetPayloads(phase_schedule.payloads());
        method->SetTruePayloads(phase_schedule.payloads());
      }
      control_step(k, k * dt, static_cast<int>(k / period_steps), 1.0, false);
      if (k > 0) {
        set.samples.push_back(Sample{prev_m.q, prev_m.qd, m.qdd, m.tau});
        if (unlabeled) separation_truth.push_back(prev_context);
      }
      prev_context = phase_schedule.context();
      prev_m = m;
      plant.Step(tau);
      tau_prev = tau;
      if (diverged(&training.why)) {
        training.diverged = true;
        break;
      }
    }
    training.sets.push_back(std::move(set));
  }
  training.wall_s = Seconds(t_train, Clock::now());
  if (training.diverged) {
    outcome.status = CellStatus::kDiverged;
    outcome.error = "training phase: " + training.why;
    outcome.metrics = {{"summary", SummaryScalars(json::array(), json::array())},
                       {"per_iteration", json::array()}, {"segments", json::array()},
                       {"diverged_at", nullptr}, {"diverged_phase", "training"}};
    outcome.timing = {{"wall_s", Seconds(t_start, Clock::now())}, {"training_wall_s", training.wall_s},
                      {"cpu_s", ThreadCpuSeconds() - cpu_start}};
    return outcome;
  }
  if (!requests.empty()) method->Train(training.sets);

  // snapshots: states captured at chosen moments and drawn after the episode; capturing only
  // reads the plant, so the episode's numbers are the same with and without it
  const bool capture = options.render && options.snapshots != nullptr && options.write_snapshots;
  std::vector<SnapshotFrame> frames;
  std::vector<Eigen::Vector3d> desired_path, actual_path;
  std::vector<long> actual_steps;
  const long trail_every = std::max<long>(1, period_steps / 240);
  int switch_shots = 0;
  if (capture) {
    Eigen::VectorXd q(n), qd(n), qdd(n);
    for (long k = 0; k <= period_steps; k += trail_every) {
      traj.At(k % period_steps, q, qd, qdd);
      desired_path.push_back(sim::EndEffectorPose(arm, &dyn, q).translation());
    }
  }
  auto take = [&](const char* label, long k, int iteration) {
    if (!capture || !options.snapshots->Takes(label) || !plant.q().allFinite()) return;
    SnapshotFrame f;
    f.label = label;
    f.t = k * dt;
    f.iteration = iteration;
    f.q = plant.q();
    f.payloads = schedule.payloads();
    f.desired_path = desired_path;
    for (std::size_t i = 0; i < actual_steps.size(); ++i) {
      if (actual_steps[i] >= k - period_steps) f.actual_path.push_back(actual_path[i]);
    }
    frames.push_back(std::move(f));
  };

  // the test episode
  const auto t_test = Clock::now();
  traj.At(0, q_des, qd_des, qdd_des);
  plant.Reset(q_des, qd_des);
  sensors.Reset();
  tau_prev.setZero();
  IterationAccumulator acc(n);
  json per_iteration = json::array();
  const long total_steps = static_cast<long>(iterations) * period_steps;
  const int series_points = ep.at("series_points").get<int>();
  const long series_every = std::max<long>(1, total_steps / series_points);
  SeriesRecorder series(n, traj.has_task_path(), dt);
  // adaptation bookkeeping: per-bin mean squared joint error, and the segments between switches
  const double bin = 0.01;
  const long bin_steps = std::max<long>(1, std::lround(bin / dt));
  std::vector<double> bin_mse;
  double bin_sum = 0.0;
  long bin_count = 0;
  struct Segment {
    double start;
    int context;
    std::string name;
    long first_bin;
  };
  std::vector<Segment> segments;
  std::string why;
  double diverged_at = -1.0;
  bool have_prev = false;
  long steps_run = total_steps;
  // context bookkeeping per observed sample: the true context it was measured under, the
  // method's estimate after it
  ContextRecord contexts;
  const bool discrete = schedule.num_contexts() > 0;
  if (discrete) {
    contexts.truth.reserve(static_cast<std::size_t>(total_steps));
    contexts.online.reserve(static_cast<std::size_t>(total_steps));
  }
  int prev_context = -1;
  for (long k = 0; k < total_steps; ++k) {
    const double t = k * dt;
    const int iteration = static_cast<int>(k / period_steps);
    bool switched = false;
    if (schedule.Advance(t, dt)) {
      plant.SetPayloads(schedule.payloads());
      method->SetTruePayloads(schedule.payloads());
      if (schedule.switches() || segments.empty()) {
        segments.push_back(Segment{t, schedule.context(),
                                   schedule.context() >= 0 ? schedule.context_name(schedule.context()) : "continuous",
                                   static_cast<long>(bin_mse.size())});
        switched = segments.size() > 1;
      }
    }
    if (capture) {
      if (k % trail_every == 0) {
        actual_path.push_back(sim::EndEffectorPose(arm, &dyn, plant.q()).translation());
        actual_steps.push_back(k);
      }
      if (k == 0) take("start", k, iteration);
      if (k > 0 && k == static_cast<long>(pd_iterations) * period_steps) take("end_of_learning", k, iteration);
      if (switched && switch_shots < options.snapshots->max_switches) {
        take("switch", k, iteration);
        ++switch_shots;
      }
    }
    const bool ff = iteration >= pd_iterations;
    control_step(k, t, iteration, GainScale(iteration, pd_iterations, iterations, final_gain_scale), ff);
    // the sample completed by this measurement: previous state, this acceleration, previous torque
    if (have_prev) {
      // measured torque for the learner; the true applied torque is the nMSE target
      const Sample s{prev_m.q, prev_m.qd, m.qdd, m.tau};
      const bool held_out = (k % 2) == 1;
      if (method->Observe(s, !held_out, pred) && held_out) acc.AddHeldOut(pred, tau_prev);
      if (discrete) {
        contexts.truth.push_back(prev_context);
        contexts.online.push_back(method->EstimatedContext());
      }
    }
    prev_context = schedule.context();
    err = plant.q() - q_des;
    double task_err = -1.0;
    if (traj.has_task_path()) {
      task_err = (sim::EndEffectorPose(arm, &dyn, plant.q()).translation() - traj.TaskAt(k)).norm();
    }
    acc.AddStep(err, out.tau_ff, out.tau_fb, task_err);
    bin_sum += err.squaredNorm() / n;
    if (++bin_count == bin_steps) {
      bin_mse.push_back(bin_sum / bin_count);
      bin_sum = 0.0;
      bin_count = 0;
    }
    if (k % series_every == 0) {
      series.Add(t, plant.q(), q_des, out.tau_ff, out.tau_fb, std::sqrt(err.squaredNorm() / n), task_err,
                 schedule.mass(), schedule.context(), method->CurrentEstimates());
    }
    prev_m = m;
    have_prev = true;
    plant.Step(tau);
    tau_prev = tau;
    if (diverged(&why)) {
      diverged_at = t + dt;
      steps_run = k + 1;
      break;
    }
    if ((k + 1) % period_steps == 0) {
      per_iteration.push_back(acc.Finish(iteration));
      acc.Reset();
    }
  }
  const double test_wall = Seconds(t_test, Clock::now());
  if (capture && steps_run > 0) {
    if (plant.q().allFinite()) {
      actual_path.push_back(sim::EndEffectorPose(arm, &dyn, plant.q()).translation());
      actual_steps.push_back(steps_run);
    }
    take("end", steps_run, static_cast<int>((steps_run - 1) / period_steps));
  }

  // adaptation time after every switch
  // the window of the adaptation rule: given, or one trajectory period, over which the RMS
  // error of a settled run is constant (a shorter window ripples with the trajectory's phase)
  const double window = ep.at("adaptation_window").is_null() ? period_steps * dt
                                                              : ep.at("adaptation_window").get<double>();
  const int window_bins = std::max(1, static_cast<int>(std::lround(window / bin)));
  const std::vector<double> rms = WindowedRms(bin_mse, window_bins);
  json seg_json = json::array();
  for (std::size_t s = 0; s < segments.size(); ++s) {
    const long b0 = segments[s].first_bin;
    const long b1 = s + 1 < segments.size() ? segments[s + 1].first_bin : static_cast<long>(rms.size());
    const double end = s + 1 < segments.size() ? segments[s + 1].start : segments[s].start + (b1 - b0) * bin;
    json j = {{"start", segments[s].start}, {"end", end}, {"context", segments[s].context},
              {"payload", segments[s].name}};
    if (s > 0 && b1 > b0) {
      const std::vector<double> e(rms.begin() + b0, rms.begin() + b1);
      const AdaptationResult a = AdaptationTime(e, bin, window, ep.at("adaptation_factor").get<double>(),
                                                ep.at("adaptation_delta").get<double>());
      j["adaptation_time"] = a.time;
      j["censored"] = a.censored;
      j["settled_error"] = a.e_inf;
    } else {
      j["adaptation_time"] = nullptr;
      j["censored"] = nullptr;
    }
    seg_json.push_back(j);
  }

  // context estimation and separation
  json summary = SummaryScalars(per_iteration, seg_json);
  for (int c = 0; c < schedule.num_contexts(); ++c) contexts.names.push_back(schedule.context_name(c));
  const std::vector<OfflineContextEstimate> offline = method->OfflineContextEstimates();
  for (const OfflineContextEstimate& o : offline) contexts.offline.emplace_back(o.name, o.context);
  contexts.separation_truth = separation_truth;
  contexts.separation = method->SeparationHistory();
  const json context_json = ContextMetrics(contexts, &summary);
  series.AddOffline(offline);

  outcome.metrics = {{"summary", summary},
                     {"context", context_json["context"]},
                     {"separation", context_json["separation"]},
                     {"per_iteration", per_iteration},
                     {"segments", seg_json},
                     {"saturated_steps", saturated_steps},
                     {"method", method->Diagnostics()},
                     {"diverged_at", diverged_at >= 0 ? json(diverged_at) : json(nullptr)}};
  outcome.series = series.ToJson();
  const double sim_s = plant.time();
  outcome.timing = {{"wall_s", Seconds(t_start, Clock::now())},
                    {"training_wall_s", training.wall_s},
                    {"test_wall_s", test_wall},
                    {"sim_s", sim_s},
                    {"sim_per_wall", test_wall > 0 ? sim_s / test_wall : 0.0},
                    {"cpu_s", ThreadCpuSeconds() - cpu_start}};
  if (diverged_at >= 0) {
    outcome.status = CellStatus::kDiverged;
    outcome.error = why;
  }
  if (!frames.empty()) {
    SnapshotFiles files = options.write_snapshots(cell, arm, frames);
    outcome.snapshots = std::move(files.snapshots);
    outcome.filmstrip = files.filmstrip;
    outcome.timing["render_wall_s"] = files.wall_s;
  }
  return outcome;
}

}  // namespace adb::harness
