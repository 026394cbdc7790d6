#include "harness/episode_settings.h"

#include <unistd.h>

#include <cstdio>
#include <set>

#include "common/config_error.h"
#include "common/json_fields.h"
#include "harness/episode_config.h"

namespace adb::harness {
namespace {

using nlohmann::json;

// `path` + "." + `key`, or `key` at the top level
std::string Join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

// unknown keys of `j` and missing ones, against `keys` (all required but `optional`)
void CheckKeys(const json& j, const std::set<std::string>& keys, const std::string& file,
               const std::string& path, const std::set<std::string>& optional = {}) {
  if (!j.is_object()) {
    throw ConfigError(file, path, std::string("must be an object, got ") + j.type_name());
  }
  std::string names;
  for (const std::string& k : keys) names += (names.empty() ? "" : ", ") + k;
  for (const auto& [key, v] : j.items()) {
    if (keys.count(key) == 0) {
      throw ConfigError(file, Join(path, key), "unknown key (allowed: " + names + ")");
    }
  }
  for (const std::string& k : keys) {
    if (!j.contains(k) && optional.count(k) == 0) throw ConfigError(file, Join(path, k), "missing");
  }
}

std::string String(const json& j, const std::string& file, const std::string& path) {
  if (!j.is_string()) {
    throw ConfigError(file, path, std::string("must be a string, got ") + j.type_name());
  }
  return j.get<std::string>();
}

// an array of n finite numbers (>= 0 when `non_negative`)
Eigen::VectorXd Vector(const json& j, int n, bool non_negative, const std::string& file,
                       const std::string& path) {
  if (!j.is_array() || static_cast<int>(j.size()) != n) {
    throw ConfigError(file, path,
                      "must be an array of " + std::to_string(n) + " numbers, got " + j.dump());
  }
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) {
    const std::string p = path + "[" + std::to_string(i) + "]";
    v[i] = non_negative ? JsonNonNegative(j[i], file, p) : JsonNumber(j[i], file, p);
  }
  return v;
}

RobotSettings ParseRobot(const json& j, const std::string& file, const std::string& path) {
  CheckKeys(j,
            {"name", "urdf", "urdf_xml", "nq", "q0", "amplitude", "kp", "kd", "trajectory",
             "period", "figure_eight", "natural_frequency", "damping_ratio"},
            file, path);
  RobotSettings r;
  r.name = String(j["name"], file, Join(path, "name"));
  r.urdf = String(j["urdf"], file, Join(path, "urdf"));
  r.urdf_xml = String(j["urdf_xml"], file, Join(path, "urdf_xml"));
  r.nq = JsonInteger(j["nq"], 1, file, Join(path, "nq"));
  r.q0 = Vector(j["q0"], r.nq, false, file, Join(path, "q0"));
  r.amplitude = Vector(j["amplitude"], r.nq, true, file, Join(path, "amplitude"));
  r.kp = Vector(j["kp"], r.nq, true, file, Join(path, "kp"));
  r.kd = Vector(j["kd"], r.nq, true, file, Join(path, "kd"));
  const std::string trajectory = String(j["trajectory"], file, Join(path, "trajectory"));
  if (trajectory == "joint_sines") {
    r.trajectory = TrajectoryKind::kJointSines;
  } else if (trajectory == "figure_eight") {
    r.trajectory = TrajectoryKind::kFigureEight;
  } else {
    throw ConfigError(file, Join(path, "trajectory"),
                      "must be \"joint_sines\" or \"figure_eight\", got \"" + trajectory + "\"");
  }
  r.period = JsonPositive(j["period"], file, Join(path, "period"));
  const std::string eight_path = Join(path, "figure_eight");
  const json& eight = j["figure_eight"];
  CheckKeys(eight, {"center", "size"}, file, eight_path);
  if (!eight["center"].is_null()) {
    r.figure_eight_center = Vector(eight["center"], 3, false, file, eight_path + ".center");
  }
  const Eigen::VectorXd size = Vector(eight["size"], 2, true, file, eight_path + ".size");
  r.figure_eight_width = size[0];
  r.figure_eight_height = size[1];
  r.natural_frequency = JsonPositive(j["natural_frequency"], file, Join(path, "natural_frequency"));
  r.damping_ratio = JsonPositive(j["damping_ratio"], file, Join(path, "damping_ratio"));
  return r;
}

MethodSettings ParseMethod(const json& j, const std::string& file, const std::string& path) {
  CheckKeys(j, {"name", "params", "label"}, file, path, {"label"});
  MethodSettings m;
  m.name = String(j["name"], file, Join(path, "name"));
  m.label = j.contains("label") ? String(j["label"], file, Join(path, "label")) : m.name;
  if (!j["params"].is_object()) {
    throw ConfigError(file, Join(path, "params"),
                      std::string("must be an object, got ") + j["params"].type_name());
  }
  m.params = j["params"];
  return m;
}

LoadSettings ParseLoad(const json& j, const std::string& file, const std::string& path) {
  if (!j.is_object()) {
    throw ConfigError(file, path, std::string("must be an object, got ") + j.type_name());
  }
  LoadSettings l;
  if (!j.contains("type")) throw ConfigError(file, Join(path, "type"), "missing");
  l.type = String(j["type"], file, Join(path, "type"));
  l.name = j.contains("name") ? String(j["name"], file, Join(path, "name")) : l.type;
  l.canonical = j;
  return l;
}

NoiseSettings ParseNoise(const json& j, const std::string& file, const std::string& path) {
  CheckKeys(j, {"name", "q", "qd", "tau", "qdd_cutoff_hz"}, file, path);
  const json canonical = ResolveNoiseEntry(j, file, path);  // the resolver's own checks
  NoiseSettings n;
  n.name = canonical["name"].get<std::string>();
  n.sensors.q_std = canonical["q"].get<double>();
  n.sensors.qd_std = canonical["qd"].get<double>();
  n.sensors.tau_std = canonical["tau"].get<double>();
  n.sensors.qdd_cutoff_hz = canonical["qdd_cutoff_hz"].get<double>();
  return n;
}

EpisodeSettings ParseEpisode(const json& j, const std::string& file, const std::string& path) {
  CheckKeys(j,
            {"dt", "iterations", "pd_iterations", "final_gain_scale", "rk4", "training_iterations",
             "series_points", "divergence_velocity_factor", "adaptation_window", "adaptation_delta",
             "adaptation_factor", "variation"},
            file, path);
  const json e = ResolveEpisodeSettings(j, file, path);  // the resolver's own checks
  EpisodeSettings s;
  s.dt = e["dt"].get<double>();
  s.iterations = e["iterations"].get<int>();
  s.pd_iterations = e["pd_iterations"].get<int>();
  s.final_gain_scale = e["final_gain_scale"].get<double>();
  s.rk4 = e["rk4"].get<bool>();
  s.training_iterations = e["training_iterations"].get<int>();
  s.series_points = e["series_points"].get<int>();
  s.divergence_velocity_factor = e["divergence_velocity_factor"].get<double>();
  if (!e["adaptation_window"].is_null()) s.adaptation_window = e["adaptation_window"].get<double>();
  s.adaptation_delta = e["adaptation_delta"].get<double>();
  s.adaptation_factor = e["adaptation_factor"].get<double>();
  const json& v = e["variation"];
  s.variation.initial_q = v["initial_q"].get<double>();
  s.variation.initial_qd = v["initial_qd"].get<double>();
  s.variation.phase = v["phase"].get<double>();
  s.variation.amplitude = v["amplitude"].get<double>();
  return s;
}

// a duration `seconds` at `path` counted in control steps: at least one step and at most
// `limit_s` (the span it divides, named `span`)
void CheckDuration(double seconds, double dt, double limit_s, const std::string& span,
                   const std::string& file, const std::string& path) {
  char buf[256];
  if (seconds < dt * (1.0 - 1e-9)) {
    std::snprintf(buf, sizeof buf, "%.6g s is shorter than a control step (episode.dt, %.6g s)",
                  seconds, dt);
    throw ConfigError(file, path, buf);
  }
  if (seconds > limit_s * (1.0 + 1e-9)) {
    std::snprintf(buf, sizeof buf, "%.6g s is longer than %s (%.6g s)", seconds, span.c_str(),
                  limit_s);
    throw ConfigError(file, path, buf);
  }
}

// Bounds the episode's step counts and memory: a trajectory period, the test episode and a
// default training phase, each refused (with its field) when its control steps exceed what
// an episode counts or its recordings what the machine holds; and the durations it counts in
// steps, within the test episode.
void CheckEpisodeSize(const EpisodeConfig& c, const std::string& file, const std::string& path) {
  const double period_steps = c.robot.period / c.episode.dt;
  const double nq = c.robot.nq > 0 ? c.robot.nq : 7;
  // the trajectory's tables (q, qd, qdd per step), the test episode, a training phase
  CheckSteps(period_steps, period_steps * 3.0 * nq * 8.0, "a trajectory period", period_steps, file,
             Join(path, "robot.period"));
  const double test_steps = c.episode.iterations * period_steps;
  CheckSteps(test_steps, test_steps * kTestBytesPerStep, "the test episode", period_steps, file,
             Join(path, "episode.iterations"));
  const double train_steps = c.episode.training_iterations * period_steps;
  CheckSteps(train_steps, train_steps * kTrainingBytesPerStep, "a training phase", period_steps,
             file, Join(path, "episode.training_iterations"));
  const double end = c.episode.iterations * c.robot.period;
  const std::string span = "the test episode (episode.iterations x robot.period)";
  if (c.episode.adaptation_window) {
    CheckDuration(*c.episode.adaptation_window, c.episode.dt, end, span, file,
                  Join(path, "episode.adaptation_window"));
  }
  const json& load = c.load.canonical;
  for (const char* key : {"switch_interval", "update_period"}) {
    if (load.contains(key) && load.at(key).is_number()) {
      CheckDuration(load.at(key).get<double>(), c.episode.dt, end, span, file,
                    Join(path, std::string("load.") + key));
    }
  }
}

}  // namespace

double MemoryBudgetBytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long page = ::sysconf(_SC_PAGESIZE);
  if (pages <= 0 || page <= 0) return 64e9;
  return static_cast<double>(pages) * static_cast<double>(page);
}

void CheckSteps(double steps, double bytes, const std::string& what, double period_steps,
                const std::string& file, const std::string& path) {
  char buf[320];
  if (!(steps <= kMaxEpisodeSteps)) {
    std::snprintf(buf, sizeof buf,
                  "%s of %.4g control steps is more than the %.4g an episode may count (%.4g "
                  "steps a trajectory period)",
                  what.c_str(), steps, kMaxEpisodeSteps, period_steps);
    throw ConfigError(file, path, buf);
  }
  const double budget = MemoryBudgetBytes();
  if (!(bytes <= budget)) {
    std::snprintf(buf, sizeof buf,
                  "%s of %.4g control steps needs about %.3g GB to record, more than this "
                  "machine's memory (%.3g GB)",
                  what.c_str(), steps, bytes / 1e9, budget / 1e9);
    throw ConfigError(file, path, buf);
  }
}

double EpisodeSettings::GainScale(int iteration) const {
  if (iteration < pd_iterations || iterations - 1 <= pd_iterations) {
    return iteration < pd_iterations ? 1.0 : final_gain_scale;
  }
  const double f =
      static_cast<double>(iteration - pd_iterations) / (iterations - 1 - pd_iterations);
  return 1.0 + f * (final_gain_scale - 1.0);
}

EpisodeConfig ParseEpisodeConfig(const json& config, const std::string& file,
                                 const std::string& path) {
  CheckKeys(config, {"robot", "method", "load", "noise", "seed", "episode"}, file, path);
  EpisodeConfig c;
  c.robot = ParseRobot(config["robot"], file, Join(path, "robot"));
  c.method = ParseMethod(config["method"], file, Join(path, "method"));
  c.load = ParseLoad(config["load"], file, Join(path, "load"));
  c.noise = ParseNoise(config["noise"], file, Join(path, "noise"));
  const json& seed = config["seed"];
  if (!seed.is_number_unsigned() && !(seed.is_number_integer() && seed.get<std::int64_t>() >= 0)) {
    throw ConfigError(file, Join(path, "seed"),
                      "must be a non-negative integer, got " + seed.dump());
  }
  c.seed = seed.get<std::uint64_t>();
  c.episode = ParseEpisode(config["episode"], file, Join(path, "episode"));
  // times given in trajectory periods, in seconds of this robot's trajectory
  if (c.load.canonical.contains("periods") && c.load.canonical.at("periods").is_number()) {
    c.load.canonical["time"] = c.load.canonical.at("periods").get<double>() * c.robot.period;
  }
  if (c.load.canonical.contains("min_dwell_periods") &&
      c.load.canonical.at("min_dwell_periods").is_number()) {
    c.load.canonical["min_dwell"] =
        c.load.canonical.at("min_dwell_periods").get<double>() * c.robot.period;
  }
  // a sudden switch after the end of the test episode would never happen
  if (c.load.type == "sudden" && c.load.canonical.contains("time") &&
      c.load.canonical.at("time").is_number()) {
    const double t = c.load.canonical.at("time").get<double>();
    const double end = c.episode.iterations * c.robot.period;
    if (!(t < end)) {
      char buf[160];
      std::snprintf(buf, sizeof buf,
                    "the switch at %g s is not within the test episode (%d periods of %g s: "
                    "%g s)",
                    t, c.episode.iterations, c.robot.period, end);
      throw ConfigError(
          file, Join(path, c.load.canonical.contains("periods") ? "load.periods" : "load.time"),
          buf);
    }
  }
  CheckEpisodeSize(c, file, path);
  return c;
}

}  // namespace adb::harness
