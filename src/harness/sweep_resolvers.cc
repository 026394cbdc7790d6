// The real entry resolvers of a sweep, kept apart from sweep_config.cc so that code which
// injects its own resolvers (the tests) does not link the physics side.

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
  r.label = EntryLabel;
  r.cell = [](const nlohmann::json& config, const std::string& file) {
    ParseEpisodeConfig(config, file);
  };
  return r;
}

}  // namespace adb::harness
