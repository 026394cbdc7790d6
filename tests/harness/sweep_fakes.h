#pragma once

// Fakes for the sweep tests: a method registry, entry resolvers that need no assets, a runner
// whose numbers are a pure function of the cell configuration, and a scratch directory.

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "common/config_error.h"
#include "common/json_io.h"
#include "harness/cell.h"
#include "harness/method.h"
#include "harness/sweep_config.h"

namespace adb::harness::test {

namespace fs = std::filesystem;
using nlohmann::json;

/// Methods "pd" (no parameters), "lwpr" (w_gen in (0, 1), init_D > 0), "unstable" (its cells
/// diverge) and "broken" (its runner throws).
inline MethodRegistry FakeRegistry() {
  MethodRegistry r;
  auto make = [](const MethodContext&) -> std::unique_ptr<Method> { return nullptr; };
  r.Register({"pd", "low-gain PD", {}, {}, make});
  ParamSpec w_gen{"w_gen", 0.2, "", [](const json& v) -> std::string {
                    const double x = v.get<double>();
                    if (x > 0.0 && x < 1.0) return "";
                    return "must be in (0, 1), got " + v.dump();
                  }};
  ParamSpec init_d{"init_D", 25.0, "", [](const json& v) -> std::string {
                     return v.get<double>() > 0 ? "" : "must be > 0, got " + v.dump();
                   }};
  r.Register({"lwpr", "one LWPR model", {w_gen, init_d}, {}, make});
  r.Register({"unstable", "diverges", {}, {}, make});
  r.Register({"broken", "throws", {}, {}, make});
  return r;
}

/// Resolvers: robots "arm3" and "iiwa14" or {"name", ...}; loads by name or inline object;
/// noise a number or {"name", "q", ...}; episode {"duration": s} (default 1).
inline SweepResolvers FakeResolvers() {
  SweepResolvers r;
  r.robot = [](const json& e, const std::string& file, const std::string& path,
               const fs::path& assets) -> json {
    if (e.is_string()) {
      const std::string name = e.get<std::string>();
      if (name != "arm3" && name != "iiwa14") {
        throw ConfigError(file, path, "unknown robot '" + name + "'; known robots: arm3, iiwa14");
      }
      return {{"name", name}, {"urdf", (assets / "robots" / (name + ".urdf")).string()}};
    }
    if (e.is_object() && e.contains("name")) return e;
    throw ConfigError(file, path, "bad robot entry");
  };
  r.load = [](const json& e, const std::string& file, const std::string& path, const fs::path&,
              const std::vector<json>& robots) -> json {
    if (robots.empty()) throw std::logic_error("loads resolved before robots");
    if (e.is_string()) return {{"name", e}, {"type", "static"}};
    if (e.is_object() && e.contains("name")) return e;
    throw ConfigError(file, path, "bad load entry");
  };
  r.noise = [](const json& e, const std::string& file, const std::string& path) -> json {
    if (e.is_number()) {
      if (e.get<double>() < 0) throw ConfigError(file, path, "resolver saw a negative noise");
      return {{"name", e.dump()}, {"q", e}, {"qd", e}, {"tau", 0}, {"qdd_cutoff_hz", 0}};
    }
    if (e.is_object() && e.contains("name")) return e;
    throw ConfigError(file, path, "bad noise entry");
  };
  r.episode = [](const json& e, const std::string& file, const std::string& path) -> json {
    json out = {{"duration", 1.0}};
    if (e.is_null()) return out;
    if (!e.is_object()) throw ConfigError(file, path, "must be an object");
    for (const auto& [k, v] : e.items()) {
      if (k != "duration") throw ConfigError(file, path + "." + k, "unknown key");
      out[k] = v;
    }
    return out;
  };
  r.label = [](const json& c) { return c.at("name").get<std::string>(); };
  return r;
}

/// A small valid sweep: 2 robots × 2 methods × 2 loads × 2 noise levels × 3 seeds = 48 cells.
inline json SmallSweepDoc() {
  return json::parse(R"({
    "name": "small", "description": "fake sweep",
    "robots": ["arm3", "iiwa14"],
    "methods": ["pd", {"name": "lwpr", "params": {"w_gen": 0.1}}],
    "loads": ["static_1kg", "switch_2"],
    "noise": [0, 0.01],
    "seeds": [1, 2, 3],
    "episode": {"duration": 2.0}})");
}

/// Deterministic fake metrics of a cell: a pure function of its configuration.
inline CellOutcome FakeOutcome(const CellSpec& cell) {
  const std::string method = cell.config.at("method").at("name").get<std::string>();
  if (method == "broken") throw std::runtime_error("broken method exploded");
  CellOutcome out;
  const double seed = cell.config.at("seed").get<double>();
  const double noise = cell.config.at("noise").at("q").get<double>();
  const double base = method == "pd" ? 1.0 : 0.1;
  out.metrics["summary"] = {{"nmse", base * (1.0 + 0.1 * seed) + noise},
                            {"feedback_ratio", base / (1.0 + seed)},
                            {"tracking_error", base * seed * seed},
                            {"task_space_error", nullptr}};
  out.metrics["per_iteration"] = json::array({{{"iteration", 0}, {"nmse", {seed, seed + 1}}}});
  out.series = {{"t", {0.0, 0.5, 1.0}}, {"e", {seed, seed / 2, seed / 4}}};
  out.timing = {{"wall_s", 0.0}, {"sim_s", 1.0}};
  if (method == "unstable") {
    out.status = CellStatus::kDiverged;
    out.error = "joint 2 velocity beyond limit at t = 0.4 s";
    out.metrics["diverged_at"] = 0.4;
  }
  return out;
}

/// A scratch directory per test, removed afterwards.
class ScratchDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("adb_harness_" + std::to_string(::getpid()) + "_" +
                                        info->test_suite_name() + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  /// Writes `doc` as a file in the scratch directory; returns its path.
  fs::path WriteDoc(const std::string& name, const json& doc) {
    const fs::path p = dir_ / name;
    WriteFileAtomic(p, doc.dump(2));
    return p;
  }
  fs::path dir_;
};

}  // namespace adb::harness::test
