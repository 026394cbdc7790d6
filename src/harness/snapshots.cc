#include "harness/snapshots.h"

#include <algorithm>
#include <set>

#include "common/config_error.h"
#include "common/json_fields.h"
#include "harness/sweep_config.h"

namespace adb::harness {
namespace {

using nlohmann::json;

const std::set<std::string> kMoments = {"start", "end_of_learning", "switch", "end"};

std::string Join(const std::set<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// a non-empty array of strings, each in `allowed` (named `what` in messages)
std::vector<std::string> StringList(const json& j, const std::string& file, const std::string& path,
                                    const std::set<std::string>& allowed, const std::string& what) {
  if (!j.is_array() || j.empty()) {
    throw ConfigError(file, path, "must be a non-empty array of " + what + ", got " + j.dump());
  }
  std::vector<std::string> out;
  for (std::size_t i = 0; i < j.size(); ++i) {
    const std::string p = path + "[" + std::to_string(i) + "]";
    if (!j[i].is_string()) throw ConfigError(file, p, "must be a string, got " + j[i].dump());
    const std::string s = j[i].get<std::string>();
    if (allowed.count(s) == 0) {
      throw ConfigError(file, p,
                        "'" + s + "' is not one of the sweep's " + what + ": " + Join(allowed));
    }
    if (std::find(out.begin(), out.end(), s) != out.end()) {
      throw ConfigError(file, p, "'" + s + "' is listed twice");
    }
    out.push_back(s);
  }
  return out;
}

Eigen::Vector3d Point(const json& j, const std::string& file, const std::string& path) {
  if (!j.is_array() || j.size() != 3) {
    throw ConfigError(file, path, "must be an array [x, y, z] of 3 numbers, got " + j.dump());
  }
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) v[i] = JsonNumber(j[i], file, path + "[" + std::to_string(i) + "]");
  return v;
}

template <typename T>
bool Matches(const std::vector<T>& filter, const T& value) {
  return filter.empty() || std::find(filter.begin(), filter.end(), value) != filter.end();
}

}  // namespace

bool SnapshotSettings::Takes(const std::string& moment) const {
  return std::find(at.begin(), at.end(), moment) != at.end();
}

const SnapshotCamera* SnapshotSettings::CameraFor(const std::string& label) const {
  for (const auto& [name, camera] : cameras) {
    if (name == label) return &camera;
  }
  return nullptr;
}

SnapshotSettings ParseSnapshotSettings(const json& j, const std::string& file,
                                       const std::string& path, const SweepGrid& cells) {
  if (!j.is_object()) {
    throw ConfigError(file, path, std::string("must be an object, got ") + j.type_name());
  }
  JsonCheckKeys(j,
                {"at", "robots", "methods", "loads", "noise", "seeds", "cells", "width", "height",
                 "supersample", "max_switches", "filmstrip_height", "cameras"},
                file, path);
  std::set<std::string> robots, methods, loads, noise, ids;
  std::set<std::uint64_t> seeds;
  // the labels of the grid's axes; its ids only when asked for (a grid may be large)
  robots.insert(cells.robot_labels().begin(), cells.robot_labels().end());
  methods.insert(cells.method_labels().begin(), cells.method_labels().end());
  for (const json& m : cells.methods()) methods.insert(m.at("name").get<std::string>());
  loads.insert(cells.load_labels().begin(), cells.load_labels().end());
  noise.insert(cells.noise_labels().begin(), cells.noise_labels().end());
  seeds.insert(cells.seeds().begin(), cells.seeds().end());
  if (j.is_object() && j.contains("cells")) {
    for (std::size_t i = 0; i < cells.size(); ++i) ids.insert(cells.Id(i));
  }
  SnapshotSettings s;
  const std::string p = path.empty() ? "" : path + ".";
  if (j.contains("at")) s.at = StringList(j.at("at"), file, p + "at", kMoments, "moments");
  if (j.contains("robots"))
    s.robots = StringList(j.at("robots"), file, p + "robots", robots, "robots");
  if (j.contains("methods")) {
    s.methods = StringList(j.at("methods"), file, p + "methods", methods, "methods");
  }
  if (j.contains("loads")) s.loads = StringList(j.at("loads"), file, p + "loads", loads, "loads");
  if (j.contains("noise"))
    s.noise = StringList(j.at("noise"), file, p + "noise", noise, "noise levels");
  if (j.contains("cells")) s.cells = StringList(j.at("cells"), file, p + "cells", ids, "cell ids");
  if (j.contains("seeds")) {
    const json& a = j.at("seeds");
    if (!a.is_array() || a.empty()) {
      throw ConfigError(file, p + "seeds", "must be a non-empty array of seeds, got " + a.dump());
    }
    for (std::size_t i = 0; i < a.size(); ++i) {
      const std::string q = p + "seeds[" + std::to_string(i) + "]";
      if (!a[i].is_number_unsigned()) {
        throw ConfigError(file, q, "must be a non-negative integer, got " + a[i].dump());
      }
      const std::uint64_t seed = a[i].get<std::uint64_t>();
      if (seeds.count(seed) == 0)
        throw ConfigError(file, q, a[i].dump() + " is not a seed of the sweep");
      s.seeds.push_back(seed);
    }
  }
  auto integer = [&](const char* key, int lo, int hi, int* out) {
    if (!j.contains(key)) return;
    const int v = JsonInteger(j.at(key), lo, file, p + key);
    if (v > hi) {
      throw ConfigError(file, p + key,
                        "must be at most " + std::to_string(hi) + ", got " + std::to_string(v));
    }
    *out = v;
  };
  integer("width", 16, 4096, &s.width);
  integer("height", 16, 4096, &s.height);
  integer("supersample", 1, 4, &s.supersample);
  integer("max_switches", 0, 1000, &s.max_switches);
  integer("filmstrip_height", 16, 1024, &s.filmstrip_height);
  if (j.contains("cameras")) {
    const json& c = j.at("cameras");
    if (!c.is_object()) {
      throw ConfigError(
          file, p + "cameras",
          std::string("must be an object keyed by robot label, got ") + c.type_name());
    }
    for (const auto& [label, cam] : c.items()) {
      const std::string q = p + "cameras." + label;
      if (robots.count(label) == 0) {
        throw ConfigError(file, q,
                          "'" + label + "' is not one of the sweep's robots: " + Join(robots));
      }
      if (!cam.is_object())
        throw ConfigError(file, q, std::string("must be an object, got ") + cam.type_name());
      JsonCheckKeys(cam, {"eye", "target", "fov"}, file, q);
      SnapshotCamera sc;
      if (cam.contains("eye")) sc.eye = Point(cam.at("eye"), file, q + ".eye");
      if (cam.contains("target")) sc.target = Point(cam.at("target"), file, q + ".target");
      if (cam.contains("fov")) {
        const double fov = JsonPositive(cam.at("fov"), file, q + ".fov");
        if (fov >= 170.0)
          throw ConfigError(file, q + ".fov",
                            "must be below 170 degrees, got " + cam.at("fov").dump());
        sc.fov_deg = fov;
      }
      if (sc.eye && sc.target && (*sc.eye - *sc.target).norm() < 1e-6) {
        throw ConfigError(file, q, "eye and target must differ");
      }
      s.cameras.emplace_back(label, sc);
    }
  }
  return s;
}

bool SnapshotSelects(const SnapshotSettings& s, const SweepCell& cell) {
  const std::string& method_name = cell.method_name;
  const bool method_ok =
      s.methods.empty() ||
      std::find(s.methods.begin(), s.methods.end(), cell.labels.method) != s.methods.end() ||
      std::find(s.methods.begin(), s.methods.end(), method_name) != s.methods.end();
  return method_ok && Matches(s.robots, cell.labels.robot) && Matches(s.loads, cell.labels.load) &&
         Matches(s.noise, cell.labels.noise) && Matches(s.cells, cell.spec.id) &&
         Matches(s.seeds, cell.seed);
}

}  // namespace adb::harness
