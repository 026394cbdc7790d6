#include "harness/episode_config.h"

#include <cmath>
#include <numbers>
#include <set>
#include <sstream>

#include "common/config_error.h"
#include "common/json_fields.h"
#include "common/json_io.h"
#include "harness/load_schedule.h"
#include "sim/dynamics.h"
#include "sim/payload.h"
#include "sim/urdf_loader.h"

namespace adb::harness {
namespace {

// A file path an entry of the configuration file `file` gives (a name without a separator or
// an extension is an asset instead): confined to the tree it is run in (JsonCheckEntryPath).
// One typed on the command line (no file) may point anywhere.
void CheckFilePath(const std::string& entry, const std::string& extension, const std::string& file,
                   const std::string& path) {
  if (!file.empty()) JsonCheckEntryPath(entry, extension, file, path);
}

using nlohmann::json;
namespace fs = std::filesystem;

// gain derivation: kp = w^2 (M_ii(q0) + floor), kd = 2 zeta w (M_ii(q0) + floor)
constexpr double kDefaultNaturalFrequency = 20.0;  // [rad/s]  // [rad/s]  // [rad/s]  // [rad/s]
constexpr double kDefaultDampingRatio = 1.0;
constexpr double kGainInertiaFloor = 0.05;  // [kg m^2], keeps distal gains above friction

json Vector(const json& j, int n, const std::string& file, const std::string& path, bool positive) {
  if (!j.is_array() || static_cast<int>(j.size()) != n) {
    throw ConfigError(
        file, path,
        "must be an array of " + std::to_string(n) + " numbers (one per joint), got " + j.dump());
  }
  json out = json::array();
  for (int i = 0; i < n; ++i) {
    const std::string p = path + "[" + std::to_string(i) + "]";
    out.push_back(positive ? JsonPositive(j[i], file, p) : JsonNumber(j[i], file, p));
  }
  return out;
}

std::string Str(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

// a payload reference: asset name, path, inline object, "none" or null -> canonical or null
json ResolvePayload(const json& p, const std::string& file, const std::string& path,
                    const fs::path& assets_dir, const std::vector<json>& robots,
                    const std::vector<sim::ArmModel>& arms) {
  if (p.is_null() || (p.is_string() && p.get<std::string>() == "none")) return nullptr;
  sim::PayloadSpec spec;
  std::string where_file = file;
  if (p.is_string()) {
    const std::string name = p.get<std::string>();
    if (name.find('/') != std::string::npos || name.find(".json") != std::string::npos) {
      CheckFilePath(name, ".json", file, path);
    }
    try {
      spec = sim::LoadPayloadSpec(name, assets_dir);
    } catch (const ConfigError& e) {
      // name the sweep field that pointed at the bad payload
      throw ConfigError(file, path, e.what());
    }
  } else if (p.is_object()) {
    spec = sim::ParsePayloadSpec(p, file, path);
    if (spec.name.empty()) spec.name = "inline";
  } else {
    throw ConfigError(
        file, path, "must be a payload name, a payload object, \"none\" or null, got " + p.dump());
  }
  // the payload must fit every robot of the sweep
  for (std::size_t r = 0; r < arms.size(); ++r) {
    try {
      sim::AttachPayload(arms[r], spec, file, path);
    } catch (const ConfigError& e) {
      throw ConfigError(
          "", "", std::string(e.what()) + " (robot " + robots[r]["name"].get<std::string>() + ")");
    }
  }
  const Matrix3d& I = spec.inertia.inertia;
  return json{{"name", spec.name},
              {"link", spec.frame},
              {"mass", spec.inertia.mass},
              {"com", {spec.inertia.com.x(), spec.inertia.com.y(), spec.inertia.com.z()}},
              {"inertia", {I(0, 0), I(0, 1), I(0, 2), I(1, 1), I(1, 2), I(2, 2)}}};
}

}  // namespace

json ResolveRobotEntry(const json& entry, const std::string& file, const std::string& path,
                       const fs::path& assets_dir) {
  json in = entry;
  if (entry.is_string()) {
    in = json{{"name", entry}};
  } else if (!entry.is_object()) {
    throw ConfigError(file, path,
                      "must be a robot name, a URDF path or an object, got " + entry.dump());
  }
  JsonCheckKeys(in,
                {"name", "urdf", "label", "kp", "kd", "q0", "amplitude", "trajectory", "period",
                 "natural_frequency", "damping_ratio", "figure_eight"},
                file, path);
  if (in.contains("name") == in.contains("urdf")) {
    throw ConfigError(file, path,
                      "give exactly one of name (a robot of assets/robots) or urdf (a path)");
  }
  fs::path urdf;
  std::string label;
  try {
    if (in.contains("name")) {
      if (!in["name"].is_string()) throw ConfigError(file, path + ".name", "must be a string");
      label = in["name"].get<std::string>();
      if (label.find('/') != std::string::npos || label.find(".urdf") != std::string::npos) {
        CheckFilePath(label, ".urdf", file, entry.is_string() ? path : path + ".name");
      }
      try {
        urdf = sim::ResolveRobotPath(label, assets_dir);
      } catch (const ConfigError& e) {
        // name the sweep entry that pointed at the missing robot or file
        throw ConfigError(file, entry.is_string() ? path : path + ".name", e.what());
      }
    } else {
      if (!in["urdf"].is_string()) throw ConfigError(file, path + ".urdf", "must be a string");
      urdf = in["urdf"].get<std::string>();
      CheckFilePath(urdf.string(), ".urdf", file, path + ".urdf");
      if (urdf.is_relative() && !fs::exists(urdf) &&
          fs::exists(fs::path(file).parent_path() / urdf)) {
        urdf = fs::path(file).parent_path() / urdf;
      }
      std::error_code ec;
      if (!fs::exists(urdf, ec))
        throw ConfigError(file, path + ".urdf", "no such file " + urdf.string());
      label = urdf.stem().string();
    }
  } catch (const ConfigError& e) {
    if (!e.file().empty() || e.path().rfind(path, 0) == 0) throw;
    throw ConfigError(file, path, e.what());
  }
  if (in.contains("label")) {
    if (!in["label"].is_string()) throw ConfigError(file, path + ".label", "must be a string");
    label = in["label"].get<std::string>();
  }
  // the robot travels with the cell as its URDF text, so a cell's id and numbers do not depend
  // on where the file was (shards run from different checkouts agree) but do change with it
  std::string xml;
  sim::ArmModel arm;
  try {
    xml = ReadTextFile(urdf);
    arm = sim::ParseArmModel(xml, urdf.string());
  } catch (const ConfigError& e) {
    // an unreadable or malformed URDF: its own message, at the sweep entry that named it
    throw ConfigError(file, in.contains("urdf") ? path + ".urdf" : path, e.what());
  }
  const int n = arm.nq;

  json out;
  out["name"] = label;
  out["urdf"] = urdf.filename().string();
  out["urdf_xml"] = xml;
  out["nq"] = n;
  // default pose: mid-range, every second joint bent by 30 % of its half range (away from the
  // straight, singular configuration)
  json q0 = json::array();
  for (int i = 0; i < n; ++i) {
    const sim::JointModel& j = arm.joints[i];
    double mid = 0.0, half = std::numbers::pi;
    if (std::isfinite(j.lower) && std::isfinite(j.upper)) {
      mid = 0.5 * (j.lower + j.upper);
      half = 0.5 * (j.upper - j.lower);
    }
    const double bend = (i % 2 == 1) ? 0.3 * half * (((i / 2) % 2 == 0) ? 1.0 : -1.0) : 0.0;
    q0.push_back(mid + bend);
  }
  if (in.contains("q0")) q0 = Vector(in["q0"], n, file, path + ".q0", false);
  for (int i = 0; i < n; ++i) {
    const double v = q0[i].get<double>();
    if (v < arm.joints[i].lower || v > arm.joints[i].upper) {
      throw ConfigError(file, path + ".q0[" + std::to_string(i) + "]",
                        "outside the joint limits [" + Str(arm.joints[i].lower) + ", " +
                            Str(arm.joints[i].upper) + "]");
    }
  }
  out["q0"] = q0;
  // trajectory: joint-space sines for short arms, a task-space figure-eight for 6+ joints
  std::string trajectory = n >= 6 ? "figure_eight" : "joint_sines";
  if (in.contains("trajectory")) {
    if (!in["trajectory"].is_string() ||
        (in["trajectory"] != "joint_sines" && in["trajectory"] != "figure_eight")) {
      throw ConfigError(
          file, path + ".trajectory",
          "must be \"joint_sines\" or \"figure_eight\", got " + in["trajectory"].dump());
    }
    trajectory = in["trajectory"].get<std::string>();
  }
  out["trajectory"] = trajectory;
  out["period"] = in.contains("period") ? JsonPositive(in["period"], file, path + ".period")
                                        : (trajectory == "figure_eight" ? 8.0 : 4.0);
  // amplitudes of the joint sines: a quarter of the half range, at most 0.6 rad
  json amplitude = json::array();
  for (int i = 0; i < n; ++i) {
    const sim::JointModel& j = arm.joints[i];
    const double half =
        std::isfinite(j.upper - j.lower) ? 0.5 * (j.upper - j.lower) : std::numbers::pi;
    amplitude.push_back(std::min(0.6, 0.25 * half));
  }
  if (in.contains("amplitude"))
    amplitude = Vector(in["amplitude"], n, file, path + ".amplitude", true);
  out["amplitude"] = amplitude;
  json eight = {{"center", nullptr}, {"size", {0.15, 0.1}}};
  if (in.contains("figure_eight")) {
    const json& f = in["figure_eight"];
    if (!f.is_object()) throw ConfigError(file, path + ".figure_eight", "must be an object");
    JsonCheckKeys(f, {"center", "size"}, file, path + ".figure_eight");
    if (f.contains("center")) {
      if (!f["center"].is_array() || f["center"].size() != 3) {
        throw ConfigError(file, path + ".figure_eight.center", "must be [x, y, z] in metres");
      }
      eight["center"] = Vector(f["center"], 3, file, path + ".figure_eight.center", false);
    }
    if (f.contains("size"))
      eight["size"] = Vector(f["size"], 2, file, path + ".figure_eight.size", true);
  }
  out["figure_eight"] = eight;
  // PD gains from the mass matrix at q0
  // explicit integration of stiff feedback: keep 2 zeta w dt well below 1
  const double w = in.contains("natural_frequency")
                       ? JsonPositive(in["natural_frequency"], file, path + ".natural_frequency")
                       : kDefaultNaturalFrequency;
  const double zeta = in.contains("damping_ratio")
                          ? JsonPositive(in["damping_ratio"], file, path + ".damping_ratio")
                          : kDefaultDampingRatio;
  sim::DynamicsData dyn(arm);
  MatrixUpTo7d M;
  Eigen::VectorXd q0v(n);
  for (int i = 0; i < n; ++i) q0v[i] = q0[i].get<double>();
  sim::MassMatrix(arm, &dyn, q0v, &M);
  json kp = json::array(), kd = json::array();
  for (int i = 0; i < n; ++i) {
    const double m = M(i, i);
    kp.push_back(w * w * m);
    kd.push_back(2.0 * zeta * w * m);
  }
  if (in.contains("kp")) kp = Vector(in["kp"], n, file, path + ".kp", true);
  if (in.contains("kd")) kd = Vector(in["kd"], n, file, path + ".kd", true);
  out["kp"] = kp;
  out["kd"] = kd;
  // the same loop in acceleration units, for computed-torque control
  out["natural_frequency"] = w;
  out["damping_ratio"] = zeta;
  return out;
}

namespace {

// a range [lo, hi] of finite numbers, lo <= hi (and lo >= 0 with `non_negative`)
json Range(const json& j, bool non_negative, const std::string& file, const std::string& path) {
  if (!j.is_array() || j.size() != 2) {
    throw ConfigError(file, path, "must be a range [lo, hi], got " + j.dump());
  }
  const double lo = JsonNumber(j[0], file, path + "[0]"), hi = JsonNumber(j[1], file, path + "[1]");
  if (non_negative && lo < 0.0) {
    throw ConfigError(file, path + "[0]", "must be >= 0, got " + j[0].dump());
  }
  if (!(lo <= hi)) throw ConfigError(file, path, "must be ordered (lo <= hi), got " + j.dump());
  return json{lo, hi};
}

// the declared ranges of a random load (random_static, random_switch_continuous) into `out`:
// link, mass, com_axis, com, shape, the link checked against every robot of the sweep
void ResolveRandomLoad(const json& in, const std::string& file, const std::string& path,
                       const std::vector<json>& robots, const std::vector<sim::ArmModel>& arms,
                       json* out) {
  // the link: -1 (the last), an index or a moving link's name, on every robot
  const json link = in.value("link", json(-1));
  if (!link.is_number_integer() && !link.is_string()) {
    throw ConfigError(
        file, path + ".link",
        "must be a link index (-1: the last) or a moving link's name, got " + link.dump());
  }
  for (std::size_t r = 0; r < arms.size(); ++r) {
    if (RandomLoadLink(arms[r], link) < 0) {
      std::string names;
      for (const sim::LinkModel& l : arms[r].links) names += (names.empty() ? "" : ", ") + l.name;
      throw ConfigError(file, path + ".link",
                        "robot '" + robots[r]["name"].get<std::string>() + "' has no link " +
                            link.dump() + " (-1, 0.." + std::to_string(arms[r].nq - 1) +
                            " or one of: " + names + ")");
    }
  }
  (*out)["link"] = link;
  if (!in.contains("mass")) {
    throw ConfigError(file, path + ".mass", "missing (a range [lo, hi] in kg)");
  }
  (*out)["mass"] = Range(in["mass"], true, file, path + ".mass");
  const json axis = in.value("com_axis", json("z"));
  if (axis != "x" && axis != "y" && axis != "z") {
    throw ConfigError(file, path + ".com_axis",
                      "must be \"x\", \"y\" or \"z\", got " + axis.dump());
  }
  (*out)["com_axis"] = axis;
  (*out)["com"] =
      in.contains("com") ? Range(in["com"], false, file, path + ".com") : json{0.0, 0.0};
  // the shape: "point" or a shape object of sim::ShapeInertia, checked at unit mass
  json shape = in.value("shape", json("point"));
  if (shape == "point") shape = json{{"point", true}};
  sim::ShapeInertia(shape, 1.0, file, path + ".shape");
  (*out)["shape"] = shape;
}

}  // namespace

json ResolvePayloadEntry(const json& entry, const std::string& file, const std::string& path,
                         const fs::path& assets_dir, const std::vector<json>& robots) {
  std::vector<sim::ArmModel> arms;
  for (const json& r : robots) arms.push_back(RobotModel(r));
  // "none" in a list of payloads is the empty condition: a payload of no mass
  const bool none = entry.is_string() && entry.get<std::string>() == "none";
  const json p = ResolvePayload(none ? json{{"name", "none"}, {"mass", 0.0}} : entry, file, path,
                                assets_dir, robots, arms);
  if (p.is_null()) throw ConfigError(file, path, "must be a payload, got " + entry.dump());
  return p;
}

json ResolveLoadEntry(const json& entry, const std::string& file, const std::string& path,
                      const fs::path& assets_dir, const std::vector<json>& robots) {
  json in = entry;
  std::string in_file = file;
  std::string in_path = path;
  if (entry.is_string()) {
    const std::string name = entry.get<std::string>();
    fs::path p = name;
    if (name.find('/') == std::string::npos && name.find(".json") == std::string::npos) {
      p = assets_dir / "loads" / (name + ".json");
    } else {
      CheckFilePath(name, ".json", file, path);
    }
    std::error_code ec;
    if (!fs::exists(p, ec)) {
      throw ConfigError(file, path, "unknown load schedule '" + name + "': no file " + p.string());
    }
    in = ReadJsonFile(p);
    in_file = p.string();
    in_path = "load";
    if (in.is_object() && !in.contains("name")) in["name"] = p.stem().string();
  }
  if (!in.is_object())
    throw ConfigError(in_file, in_path, "must be a load schedule object, got " + in.dump());
  std::vector<sim::ArmModel> arms;
  for (const json& r : robots) arms.push_back(RobotModel(r));
  if (!in.contains("type") || !in["type"].is_string()) {
    throw ConfigError(in_file, in_path + ".type",
                      "missing or not a string (static, random_switch, sudden, continuous, "
                      "random_static, random_switch_continuous)");
  }
  const std::string type = in["type"].get<std::string>();
  json out;
  out["type"] = type;
  auto payload = [&](const json& p, const std::string& key) {
    return ResolvePayload(p, in_file, in_path + "." + key, assets_dir, robots, arms);
  };
  if (type == "static") {
    JsonCheckKeys(in, {"name", "type", "description", "payload"}, in_file, in_path);
    out["payload"] = payload(in.value("payload", json(nullptr)), "payload");
  } else if (type == "random_switch") {
    JsonCheckKeys(in,
                  {"name", "type", "description", "payloads", "switch_probability",
                   "switch_interval", "initial", "min_dwell", "min_dwell_periods"},
                  in_file, in_path);
    if (!in.contains("payloads") || !in["payloads"].is_array() || in["payloads"].size() < 2) {
      throw ConfigError(in_file, in_path + ".payloads", "must be an array of at least 2 payloads");
    }
    json ps = json::array();
    for (std::size_t k = 0; k < in["payloads"].size(); ++k) {
      ps.push_back(payload(in["payloads"][k], "payloads[" + std::to_string(k) + "]"));
    }
    out["payloads"] = ps;
    if (!in.contains("switch_probability"))
      throw ConfigError(in_file, in_path + ".switch_probability", "missing");
    const double p = JsonNumber(in["switch_probability"], in_file, in_path + ".switch_probability");
    if (!(p > 0.0 && p < 1.0)) {
      throw ConfigError(in_file, in_path + ".switch_probability",
                        "must be in (0, 1), got " + Str(p));
    }
    out["switch_probability"] = p;
    // the switching clock: one draw per interval (null: one per control step)
    out["switch_interval"] =
        in.contains("switch_interval") && !in["switch_interval"].is_null()
            ? json(JsonPositive(in["switch_interval"], in_file, in_path + ".switch_interval"))
            : json(nullptr);
    const int initial =
        in.contains("initial") ? JsonInteger(in["initial"], 0, in_file, in_path + ".initial") : 0;
    if (initial >= static_cast<int>(ps.size())) {
      throw ConfigError(in_file, in_path + ".initial",
                        "must index payloads (0.." + std::to_string(ps.size() - 1) + ")");
    }
    out["initial"] = initial;
    // the least dwell in seconds, or in trajectory periods of the robot (the episode resolves
    // it: robots' periods differ)
    if (in.contains("min_dwell") && in.contains("min_dwell_periods")) {
      throw ConfigError(in_file, in_path + ".min_dwell_periods",
                        "give min_dwell (seconds) or min_dwell_periods, not both");
    }
    out["min_dwell"] = in.contains("min_dwell")
                           ? JsonNonNegative(in["min_dwell"], in_file, in_path + ".min_dwell")
                           : 0.0;
    if (in.contains("min_dwell_periods")) {
      out["min_dwell_periods"] =
          JsonPositive(in["min_dwell_periods"], in_file, in_path + ".min_dwell_periods");
    }
  } else if (type == "sudden") {
    JsonCheckKeys(in, {"name", "type", "description", "before", "after", "time", "periods"},
                  in_file, in_path);
    out["before"] = payload(in.value("before", json(nullptr)), "before");
    if (!in.contains("after")) throw ConfigError(in_file, in_path + ".after", "missing");
    out["after"] = payload(in["after"], "after");
    // the switch time in seconds, or in trajectory periods of the robot
    if (in.contains("time") == in.contains("periods")) {
      throw ConfigError(in_file, in_path + ".time",
                        in.contains("time") ? "give time (seconds) or periods, not both"
                                            : "missing (seconds into the test episode, or "
                                              "periods: trajectory periods)");
    }
    if (in.contains("time")) {
      out["time"] = JsonPositive(in["time"], in_file, in_path + ".time");
    } else {
      out["periods"] = JsonPositive(in["periods"], in_file, in_path + ".periods");
    }
  } else if (type == "continuous") {
    JsonCheckKeys(in,
                  {"name", "type", "description", "payload", "mass_min", "mass_max", "mass_rate",
                   "initial_mass", "update_period"},
                  in_file, in_path);
    if (!in.contains("payload")) throw ConfigError(in_file, in_path + ".payload", "missing");
    out["payload"] = payload(in["payload"], "payload");
    if (out["payload"].is_null())
      throw ConfigError(in_file, in_path + ".payload", "must be a payload, not none");
    const double lo = in.contains("mass_min")
                          ? JsonNonNegative(in["mass_min"], in_file, in_path + ".mass_min")
                          : 0.0;
    if (!in.contains("mass_max")) throw ConfigError(in_file, in_path + ".mass_max", "missing");
    const double hi = JsonPositive(in["mass_max"], in_file, in_path + ".mass_max");
    if (!(hi > lo)) throw ConfigError(in_file, in_path + ".mass_max", "must exceed mass_min");
    out["mass_min"] = lo;
    out["mass_max"] = hi;
    out["mass_rate"] = in.contains("mass_rate")
                           ? JsonPositive(in["mass_rate"], in_file, in_path + ".mass_rate")
                           : 0.5;
    const double m0 = in.contains("initial_mass")
                          ? JsonNonNegative(in["initial_mass"], in_file, in_path + ".initial_mass")
                          : 0.5 * (lo + hi);
    if (m0 < lo || m0 > hi)
      throw ConfigError(in_file, in_path + ".initial_mass", "must lie in [mass_min, mass_max]");
    out["initial_mass"] = m0;
    out["update_period"] = in.contains("update_period") ? JsonPositive(in["update_period"], in_file,
                                                                       in_path + ".update_period")
                                                        : 0.01;
  } else if (type == "random_static") {
    JsonCheckKeys(in, {"name", "type", "description", "link", "mass", "com_axis", "com", "shape"},
                  in_file, in_path);
    ResolveRandomLoad(in, in_file, in_path, robots, arms, &out);
  } else if (type == "random_switch_continuous") {
    JsonCheckKeys(in,
                  {"name", "type", "description", "link", "mass", "com_axis", "com", "shape",
                   "switch_probability", "switch_interval", "min_dwell"},
                  in_file, in_path);
    ResolveRandomLoad(in, in_file, in_path, robots, arms, &out);
    // random_switch's clock: a draw per interval (null: per step), a switch with probability p
    const std::string pp = in_path + ".switch_probability";
    const double p =
        in.contains("switch_probability") ? JsonNumber(in["switch_probability"], in_file, pp) : 1.0;
    if (!(p > 0.0 && p <= 1.0)) throw ConfigError(in_file, pp, "must be in (0, 1], got " + Str(p));
    out["switch_probability"] = p;
    const std::string ip = in_path + ".switch_interval";
    out["switch_interval"] = in.contains("switch_interval") && !in["switch_interval"].is_null()
                                 ? json(JsonPositive(in["switch_interval"], in_file, ip))
                                 : json(nullptr);
    if (p == 1.0 && out["switch_interval"].is_null()) {
      throw ConfigError(in_file, in_path + ".switch_interval",
                        "missing: with switch_probability 1 a new load would be drawn every "
                        "control step");
    }
    out["min_dwell"] = in.contains("min_dwell")
                           ? JsonNonNegative(in["min_dwell"], in_file, in_path + ".min_dwell")
                           : 0.0;
  } else {
    throw ConfigError(in_file, in_path + ".type",
                      "unknown load schedule type '" + type +
                          "' (static, random_switch, sudden, continuous, random_static, "
                          "random_switch_continuous)");
  }
  // the label: the given name, else one made from the payloads
  if (in.contains("name")) {
    if (!in["name"].is_string()) throw ConfigError(in_file, in_path + ".name", "must be a string");
    out["name"] = in["name"];
  } else if (type == "static") {
    out["name"] = out["payload"].is_null() ? "none" : out["payload"]["name"];
  } else {
    out["name"] = type;
  }
  return out;
}

namespace {

// physical bounds of sensor noise: beyond them a "measurement" says nothing of the state
constexpr double kMaxAngleNoise = 0.5;      // rad
constexpr double kMaxVelocityNoise = 10.0;  // rad/s
constexpr double kMaxTorqueNoise = 100.0;   // N m

double BoundedNoise(const json& v, double max, const char* unit, const std::string& file,
                    const std::string& path) {
  const double s = JsonNonNegative(v, file, path);
  if (s > max) {
    throw ConfigError(file, path,
                      "must be at most " + Str(max) + " " + unit +
                          " (no sensor is that noisy; the noise is a standard deviation), got " +
                          v.dump());
  }
  return s;
}

}  // namespace

json ResolveNoiseEntry(const json& entry, const std::string& file, const std::string& path) {
  json out;
  if (entry.is_number()) {
    const double s = JsonNumber(entry, file, path);
    if (s < 0.0) throw ConfigError(file, path, "noise level must be >= 0, got " + entry.dump());
    BoundedNoise(entry, kMaxAngleNoise, "(rad and rad/s)", file, path);
    out = {{"name", entry.dump()},
           {"q", s},
           {"qd", s},
           {"tau", 0.0},
           {"qdd_cutoff_hz", s > 0 ? 20.0 : 0.0}};
    return out;
  }
  if (!entry.is_object()) {
    throw ConfigError(file, path,
                      "must be a number (a noise level) or an object, got " + entry.dump());
  }
  JsonCheckKeys(entry, {"name", "q", "qd", "tau", "qdd_cutoff_hz"}, file, path);
  out["q"] = entry.contains("q")
                 ? BoundedNoise(entry["q"], kMaxAngleNoise, "rad", file, path + ".q")
                 : 0.0;
  out["qd"] = entry.contains("qd")
                  ? BoundedNoise(entry["qd"], kMaxVelocityNoise, "rad/s", file, path + ".qd")
                  : 0.0;
  out["tau"] = entry.contains("tau")
                   ? BoundedNoise(entry["tau"], kMaxTorqueNoise, "N m", file, path + ".tau")
                   : 0.0;
  out["qdd_cutoff_hz"] =
      entry.contains("qdd_cutoff_hz")
          ? JsonNonNegative(entry["qdd_cutoff_hz"], file, path + ".qdd_cutoff_hz")
          : 0.0;
  if (entry.contains("name")) {
    if (!entry["name"].is_string()) throw ConfigError(file, path + ".name", "must be a string");
    out["name"] = entry["name"];
  } else {
    out["name"] = "q" + Str(out["q"].get<double>()) + "_qd" + Str(out["qd"].get<double>()) +
                  "_tau" + Str(out["tau"].get<double>());
  }
  return out;
}

namespace {

// the variation of a repeated experiment, by default: small against the arms' ranges (the
// sines' amplitudes are 0.15-0.6 rad), so the papers' orderings stand
constexpr double kDefaultInitialQ = 0.01;   // [rad]
constexpr double kDefaultInitialQd = 0.01;  // [rad/s]
constexpr double kDefaultPhase = 0.1;       // [rad], 1.6 % of a period
constexpr double kDefaultAmplitude = 0.03;  // a fraction of the amplitude
// beyond these it is another experiment, not a repetition
constexpr double kMaxInitialQ = 0.1;   // [rad]
constexpr double kMaxInitialQd = 0.5;  // [rad/s]
constexpr double kMaxPhase = std::numbers::pi;
constexpr double kMaxAmplitude = 0.5;

json DefaultVariation() {
  return json{{"initial_q", kDefaultInitialQ},
              {"initial_qd", kDefaultInitialQd},
              {"phase", kDefaultPhase},
              {"amplitude", kDefaultAmplitude}};
}

// `"variation"`: an object (absent keys take their defaults), true (the defaults), or "off" /
// false (all zero); canonical: the object with its four bounds
json ResolveVariation(const json& v, const std::string& file, const std::string& path) {
  if (v.is_boolean()) {
    return v.get<bool>()
               ? DefaultVariation()
               : json{{"initial_q", 0.0}, {"initial_qd", 0.0}, {"phase", 0.0}, {"amplitude", 0.0}};
  }
  if (v.is_string() && v.get<std::string>() == "off") return ResolveVariation(false, file, path);
  if (!v.is_object()) {
    throw ConfigError(file, path,
                      "must be an object {\"initial_q\", \"initial_qd\", \"phase\", "
                      "\"amplitude\"}, \"off\", true or false, got " +
                          v.dump());
  }
  JsonCheckKeys(v, {"initial_q", "initial_qd", "phase", "amplitude"}, file, path);
  json out = DefaultVariation();
  const std::pair<const char*, std::pair<double, const char*>> bounds[] = {
      {"initial_q", {kMaxInitialQ, " rad"}},
      {"initial_qd", {kMaxInitialQd, " rad/s"}},
      {"phase", {kMaxPhase, " rad (pi)"}},
      {"amplitude", {kMaxAmplitude, " (a fraction of the amplitude)"}}};
  for (const auto& [key, bound] : bounds) {
    if (!v.contains(key)) continue;
    const std::string p = path + "." + key;
    const double x = JsonNonNegative(v[key], file, p);
    if (x > bound.first) {
      throw ConfigError(file, p,
                        "must be in [0, " + Str(bound.first) + "]" + bound.second +
                            ": a perturbation of a repeated experiment, got " + v[key].dump());
    }
    out[key] = x;
  }
  return out;
}

}  // namespace

json ResolveEpisodeSettings(const json& episode, const std::string& file, const std::string& path) {
  json out = {{"dt", 0.001},
              {"iterations", 20},
              {"pd_iterations", 3},
              {"final_gain_scale", 0.5},
              {"rk4", false},
              {"training_iterations", 3},
              {"series_points", 1500},
              {"divergence_velocity_factor", 3.0},
              {"adaptation_window", nullptr},
              {"adaptation_delta", 0.001},
              {"adaptation_factor", 1.2},
              {"variation", DefaultVariation()}};
  if (episode.is_null()) return out;
  if (!episode.is_object())
    throw ConfigError(file, path, "must be an object, got " + episode.dump());
  std::set<std::string> allowed;
  for (const auto& [key, v] : out.items()) allowed.insert(key);
  JsonCheckKeys(episode, allowed, file, path);
  for (const auto& [key, v] : episode.items()) {
    const std::string p = path + "." + key;
    if (key == "rk4") {
      if (!v.is_boolean()) throw ConfigError(file, p, "must be true or false");
      out[key] = v;
    } else if (key == "iterations" || key == "series_points") {
      out[key] = JsonInteger(v, 1, file, p);
    } else if (key == "pd_iterations" || key == "training_iterations") {
      out[key] = JsonInteger(v, 0, file, p);
    } else if (key == "final_gain_scale") {
      const double s = JsonPositive(v, file, p);
      if (s > 1.0) throw ConfigError(file, p, "must be in (0, 1], got " + v.dump());
      out[key] = s;
    } else if (key == "dt") {
      const double dt = JsonPositive(v, file, p);
      if (dt > 0.01) throw ConfigError(file, p, "must be at most 0.01 s, got " + v.dump());
      out[key] = dt;
    } else if (key == "adaptation_window") {
      out[key] = v.is_null() ? json(nullptr) : json(JsonPositive(v, file, p));
    } else if (key == "adaptation_delta") {
      out[key] = JsonNonNegative(v, file, p);
    } else if (key == "variation") {
      out[key] = ResolveVariation(v, file, p);
    } else {
      out[key] = JsonPositive(v, file, p);
    }
  }
  if (out["pd_iterations"].get<int>() > out["iterations"].get<int>()) {
    throw ConfigError(file, path + ".pd_iterations", "must not exceed iterations");
  }
  return out;
}

sim::ArmModel RobotModel(const json& canonical_robot) {
  return sim::ParseArmModel(canonical_robot.at("urdf_xml").get<std::string>(),
                            canonical_robot.at("urdf").get<std::string>());
}

std::string EntryLabel(const json& canonical) {
  if (canonical.is_object() && canonical.contains("label") && canonical["label"].is_string()) {
    return canonical["label"].get<std::string>();
  }
  if (canonical.is_object() && canonical.contains("name") && canonical["name"].is_string()) {
    return canonical["name"].get<std::string>();
  }
  return canonical.dump();
}

}  // namespace adb::harness
