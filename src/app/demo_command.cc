// `adaptbench demo`: one short episode per robot and method, figures printed as a table.

#include <cstdio>
#include <filesystem>
#include <limits>

#include "app/commands.h"
#include "common/args.h"
#include "common/build_info.h"
#include "common/config_error.h"
#include "harness/episode.h"
#include "harness/episode_config.h"
#include "methods/builtin.h"

namespace adb::app {
namespace {

using nlohmann::json;

void PrintHelp() {
  std::printf(
      "usage: adaptbench demo [--robot NAME]... [--method NAME]... [--load NAME] [--noise S]\n"
      "                       [--iterations N] [--seed S] [--verbose]\n\n"
      "Runs one short episode per robot and method and prints nMSE, feedback ratio, tracking\n"
      "error and simulation speed. Defaults: robots arm3 and iiwa14, methods pd, oracle, lwpr,\n"
      "load static_1kg, noise 0, 6 iterations, seed 1.\n");
}

std::string Fmt(const json& v, const char* fmt) {
  if (!v.is_number()) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v.get<double>());
  return buf;
}

}  // namespace

int RunDemo(Args args) {
  std::vector<std::string> robots, methods;
  std::string load = "static_1kg";
  double noise = 0.0;
  int iterations = 6;
  std::uint64_t seed = 1;
  bool verbose = false;
  ArgReader a(args, "demo");
  while (a.Next()) {
    if (a.Is("--help", "-h")) {
      PrintHelp();
      return 0;
    } else if (a.Is("--robot")) {
      robots.push_back(a.Value());
    } else if (a.Is("--method")) {
      methods.push_back(a.Value());
    } else if (a.Is("--load")) {
      load = a.Value();
    } else if (a.Is("--noise")) {
      noise = a.Number();
    } else if (a.Is("--iterations")) {
      iterations = static_cast<int>(a.Integer(1, 100000));
    } else if (a.Is("--verbose", "-v")) {
      verbose = true;
    } else if (a.Is("--seed")) {
      seed = static_cast<std::uint64_t>(a.Integer(0, std::numeric_limits<long long>::max()));
    } else {
      a.Unknown();
    }
  }
  if (robots.empty()) robots = {"arm3", "iiwa14"};
  if (methods.empty()) methods = {"pd", "oracle", "lwpr"};
  const std::filesystem::path assets = std::filesystem::path(build::SourceDir()) / "assets";
  const harness::MethodRegistry& registry = methods::BuiltinMethods();

  std::printf("%-8s %-7s %-12s %9s %9s %11s %10s %9s\n", "robot", "method", "load", "nmse",
              "fb_ratio", "track_mse", "task_err_m", "sim/wall");
  for (const std::string& r : robots) {
    const json robot = harness::ResolveRobotEntry(r, "", "--robot", assets);
    const json load_json = harness::ResolveLoadEntry(load, "", "--load", assets, {robot});
    for (const std::string& m : methods) {
      const harness::MethodInfo* info = registry.Find(m);
      if (info == nullptr) throw ConfigError("", "--method", "unknown method '" + m + "'");
      harness::CellSpec cell;
      cell.id = "demo";
      cell.config = {
          {"robot", robot},
          {"method",
           {{"name", m},
            {"params", registry.ValidateParams(*info, json::object(), "", "--method")}}},
          {"load", load_json},
          {"noise", harness::ResolveNoiseEntry(noise, "", "--noise")},
          {"seed", seed},
          {"episode",
           harness::ResolveEpisodeSettings(
               {{"iterations", iterations}, {"pd_iterations", std::min(3, iterations)}}, "", "")}};
      const harness::CellOutcome out = harness::RunEpisode(cell, registry);
      const json& s = out.metrics["summary"];
      std::printf(
          "%-8s %-7s %-12s %9s %9s %11s %10s %9s%s\n", robot["name"].get<std::string>().c_str(),
          m.c_str(), load_json["name"].get<std::string>().c_str(), Fmt(s["nmse"], "%.4f").c_str(),
          Fmt(s["feedback_ratio"], "%.3f").c_str(), Fmt(s["tracking_error"], "%.2e").c_str(),
          Fmt(s["task_space_error"], "%.4f").c_str(),
          Fmt(out.timing["sim_per_wall"], "%.1fx").c_str(),
          out.status == harness::CellStatus::kOk
              ? ""
              : ("  " + std::string(harness::ToString(out.status)) + ": " + out.error).c_str());
      if (verbose) {
        for (const json& it : out.metrics["per_iteration"])
          std::printf("    %s\n", it.dump().c_str());
        std::printf("    method: %s\n", out.metrics["method"].dump().c_str());
      }
      std::fflush(stdout);
    }
  }
  return 0;
}

}  // namespace adb::app
