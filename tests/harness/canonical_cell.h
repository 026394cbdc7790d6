#pragma once

/// @file
/// A canonical cell as the sweep parser makes it (robot, method with its default parameters,
/// load, noise, seed and episode resolved from the assets), for tests that run episodes directly.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "fixture.h"
#include "harness/cell.h"
#include "harness/episode_config.h"
#include "methods/builtin.h"

namespace adb::harness {

inline CellSpec CanonicalCell(const nlohmann::json& robot, const std::string& method,
                              const nlohmann::json& load, const nlohmann::json& noise,
                              std::uint64_t seed, const nlohmann::json& episode,
                              const std::string& id = "test") {
  const nlohmann::json canonical_robot =
      ResolveRobotEntry(robot, "", "robots[0]", adb::test::AssetsDir());
  const MethodRegistry& reg = methods::BuiltinMethods();
  CellSpec c;
  c.id = id;
  c.config = {
      {"robot", canonical_robot},
      {"method",
       {{"name", method},
        {"params", reg.ValidateParams(*reg.Find(method), nlohmann::json::object(), "", "")}}},
      {"load", ResolveLoadEntry(load, "", "loads[0]", adb::test::AssetsDir(), {canonical_robot})},
      {"noise", ResolveNoiseEntry(noise, "", "noise[0]")},
      {"seed", seed},
      {"episode", ResolveEpisodeSettings(episode, "", "episode")}};
  return c;
}

}  // namespace adb::harness
