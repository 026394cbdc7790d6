#pragma once

/// @file
/// A sweep file: parsing, strict validation and the deterministic expansion of its grid
/// robot × method × load × noise × seed into cells with stable ids.
///
/// ```
/// {"name": "smoke", "description": "...",
///  "robots":  ["arm3", "path/to/arm.urdf", {"name": "iiwa14", "kp": [...]}],
///  "methods": ["pd", {"name": "lwpr", "params": {"init_D": 0.05}}],
///  "loads":   ["static_1kg", {...inline schedule}],
///  "noise":   [0, 0.01, {"name": "...", "q": ..., ...}],
///  "seeds":   [1, 2, 3] | {"first": 1, "count": 5},
///  "episode": {...},            // optional; defaults filled in by ResolveEpisodeSettings
///  "snapshots": {...}}          // optional (snapshots.h): validated, not part of any cell
/// ```
/// Every error throws ConfigError(file, "<json path>", message), e.g.
/// `sweep.json: methods[2].params.w_gen: must be in (0, 1), got 1.5`.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "harness/cell.h"
#include "harness/method.h"

namespace adb::harness {

/// The resolvers of the physics entries (episode_config.h), injected so that the parser can be
/// tested with simple fakes. BuiltinSweepResolvers() returns the real ones.
struct SweepResolvers {
  std::function<nlohmann::json(const nlohmann::json& entry, const std::string& file,
                               const std::string& path, const std::filesystem::path& assets_dir)>
      robot;
  std::function<nlohmann::json(const nlohmann::json& entry, const std::string& file,
                               const std::string& path, const std::filesystem::path& assets_dir,
                               const std::vector<nlohmann::json>& robots)>
      load;
  std::function<nlohmann::json(const nlohmann::json& entry, const std::string& file,
                               const std::string& path)>
      noise;
  std::function<nlohmann::json(const nlohmann::json& episode, const std::string& file,
                               const std::string& path)>
      episode;
  /// Optional: a payload entry of a method parameter (ParamSpec::payloads) -> its canonical
  /// object, checked against every robot (ResolvePayloadEntry). Unset, such entries stay as given.
  std::function<nlohmann::json(const nlohmann::json& entry, const std::string& file,
                               const std::string& path, const std::filesystem::path& assets_dir,
                               const std::vector<nlohmann::json>& robots)>
      payload;
  /// The results label of a canonical robot, load or noise entry.
  std::function<std::string(const nlohmann::json& canonical)> label;
  /// Optional: checks each cell's canonical configuration once the grid is built, throwing
  /// ConfigError with `file` and the path inside the configuration ("robot.kp[1]"); the parser
  /// reports it at the sweep entry the cell took it from ("robots[0].kp[1]").
  std::function<void(const nlohmann::json& config, const std::string& file)> cell;
};

/// ResolveRobotEntry, ResolveLoadEntry, ResolveNoiseEntry, ResolveEpisodeSettings,
/// ResolvePayloadEntry, EntryLabel, and ParseEpisodeConfig (episode_settings.h) for every cell.
SweepResolvers BuiltinSweepResolvers();
/// The same, and every cell's method is also made once per distinct configuration (seeds aside)
/// on its robot, trajectory and load (ProbeMethod, episode.h), so that parameters that do not fit
/// the robot or the load (an unknown link, too few reference loads) stop the sweep at parse time.
SweepResolvers BuiltinSweepResolvers(const MethodRegistry& registry);

/// The labels that group a cell in summaries: the robot, method, load and noise labels.
struct CellLabels {
  std::string robot, method, load, noise;
};

/// One cell of the expanded grid: what the runner gets, plus its labels and grid position.
struct SweepCell {
  CellSpec spec;
  CellLabels labels;
  std::uint64_t seed = 0;
  int index = 0;  // position in the full grid (robot-major, seed fastest)
  /// Why the method does not apply to the cell's load (MethodInfo::applicability), or "" when
  /// it does.
  std::string not_applicable;
};

/// A parsed, validated sweep.
struct Sweep {
  std::string file;         // the sweep file as given (used in messages), or empty
  std::string name;         // `name`, or the file's stem
  std::string description;  // `description`, or empty
  /// The resolved sweep: {"name", "description", "robots": [canonical], "methods": [{"name",
  /// "params", "label"}], "loads": [canonical], "noise": [canonical], "seeds": [...],
  /// "episode": {...}, "snapshots": opaque|null}. Written to DIR/sweep.json.
  nlohmann::json resolved;
  /// Hash of `resolved` (like a cell id): tells results of different sweeps apart.
  std::string id;
  /// The `snapshots` entry as given (null when absent; validated, see snapshots.h). Not part of
  /// any cell's configuration, so it never changes a cell id.
  nlohmann::json snapshots;
  /// The grid's cells to run, in its deterministic order.
  std::vector<SweepCell> cells;
  /// The grid's cells whose method does not apply to their load (SweepCell::not_applicable):
  /// planned, in grid order, never run; listed in sweep.json and summary.json.
  std::vector<SweepCell> not_applicable;
};

/// 64-bit FNV-1a of `bytes` (offset basis 0xcbf29ce484222325, prime 0x100000001b3).
std::uint64_t Fnv1a64(std::string_view bytes);

/// The stable id of a canonical configuration: FNV-1a 64 of `config.dump()` as 16 lowercase hex
/// digits. nlohmann::json objects keep their keys sorted, so the id does not depend on the order
/// in which keys were written.
std::string ConfigId(const nlohmann::json& config);

/// Parses and validates the sweep document `doc` read from `file` (used only in messages):
/// every method entry against `registry`, every robot, load, noise and episode entry through
/// `resolvers` (with `assets_dir`), then expands the grid.
/// @throws std::exception (ConfigError) naming `file` and the JSON path of the first bad field.
Sweep ParseSweep(const nlohmann::json& doc, const std::string& file, const MethodRegistry& registry,
                 const SweepResolvers& resolvers, const std::filesystem::path& assets_dir);

/// Reads `file` (ConfigError for a missing or malformed file) and parses it with ParseSweep.
Sweep LoadSweepFile(const std::filesystem::path& file, const MethodRegistry& registry,
                    const SweepResolvers& resolvers, const std::filesystem::path& assets_dir);

/// A deterministic 1/count of the grid: cell k belongs to shard k mod count.
struct Shard {
  int index = 0;
  int count = 1;
};

/// Parses "i/N" with 0 <= i < N.
/// @throws std::exception (ConfigError with path "--shard") otherwise.
Shard ParseShard(const std::string& text);

/// The cells of `shard`, in grid order.
std::vector<SweepCell> SelectShard(const std::vector<SweepCell>& cells, Shard shard);

}  // namespace adb::harness
