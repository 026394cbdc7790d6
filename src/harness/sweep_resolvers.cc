// The real entry resolvers of a sweep, kept apart from sweep_config.cc so that code which
// injects its own resolvers (the tests) does not link the physics side.

#include <memory>
#include <set>

#include "harness/episode.h"
#include "harness/episode_config.h"
#include "harness/episode_settings.h"
#include "harness/sweep_config.h"

namespace adb::harness {

SweepResolvers BuiltinSweepResolvers() {
  SweepResolvers r;
  r.robot = ResolveRobotEntry;
  r.load = ResolveLoadEntry;
  r.noise = ResolveNoiseEntry;
  r.episode = ResolveEpisodeSettings;
  r.payload = ResolvePayloadEntry;
  r.label = EntryLabel;
  r.cell = [](const nlohmann::json& config, const std::string& file) {
    CheckTrajectory(config, file);
  };
  return r;
}

SweepResolvers BuiltinSweepResolvers(const MethodRegistry& registry) {
  SweepResolvers r = BuiltinSweepResolvers();
  // one probe per configuration without its seed: the seed changes no parameter's feasibility
  auto probed = std::make_shared<std::set<std::string>>();
  r.cell = [registry = &registry, probed](const nlohmann::json& config, const std::string& file) {
    CheckTrajectory(config, file);
    nlohmann::json key = config;
    key.erase("seed");
    if (probed->insert(key.dump()).second) ProbeMethod(config, file, *registry);
  };
  return r;
}

}  // namespace adb::harness
