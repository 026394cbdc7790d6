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

#include <algorithm>
#include <cstddef>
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
  /// Optional: checks the canonical configuration of each combination robot × method × load ×
  /// noise (with the first seed: the seed changes no other field) once the grid is built, throwing
  /// ConfigError with `file` and the path inside the configuration ("robot.kp[1]"); the parser
  /// reports it at the sweep entry the cell took it from ("robots[0].kp[1]").
  std::function<void(const nlohmann::json& config, const std::string& file)> cell;
};

/// ResolveRobotEntry, ResolveLoadEntry, ResolveNoiseEntry, ResolveEpisodeSettings,
/// ResolvePayloadEntry, EntryLabel, and for every configuration but the seed ParseEpisodeConfig
/// (episode_settings.h) and CheckTrajectory (episode.h): a trajectory the arm cannot follow
/// stops the sweep at parse time.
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
  CellSpec spec;  // spec.config is null in a cell taken without its configuration
  CellLabels labels;
  std::string method_name;  // the method's registry name (labels.method may be a custom label)
  std::uint64_t seed = 0;
  int index = 0;  // position in the full grid (robot-major, seed fastest)
  /// Why the method does not apply to the cell's load (MethodInfo::applicability), or "" when
  /// it does.
  std::string not_applicable;
};

/// The grid robot × method × load × noise × seed of a sweep, generated on demand from its axes
/// (robot-major, seed fastest): a cell, its configuration and its id are made when asked for,
/// so a grid holds its axes alone (a million cells of one configuration cost what one does).
/// Indexable and iterable like a vector of cells, by value.
class SweepGrid {
 public:
  /// The position of a cell on each axis.
  struct Position {
    std::size_t robot = 0, method = 0, load = 0, noise = 0, seed = 0;
  };

  SweepGrid() = default;
  /// `*_labels` parallel their axes; `methods` are {"name", "params", "label"}.
  SweepGrid(std::vector<nlohmann::json> robots, std::vector<std::string> robot_labels,
            std::vector<nlohmann::json> methods, std::vector<nlohmann::json> loads,
            std::vector<std::string> load_labels, std::vector<nlohmann::json> noise,
            std::vector<std::string> noise_labels, std::vector<std::uint64_t> seeds,
            nlohmann::json episode);

  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  /// Cells of one configuration but the seed: robots × methods × loads × noise levels.
  std::size_t combinations() const { return size_ / std::max<std::size_t>(1, seeds_.size()); }
  /// The combination of the cell at `index`: cells index / seeds share all but the seed.
  std::size_t CombinationOf(std::size_t index) const { return index / seeds_.size(); }

  /// The cell at `index` (< size()) with its configuration.
  SweepCell operator[](std::size_t index) const { return Cell(index, true); }
  /// The cell at `index`; without `with_config` its spec.config stays null (cheap).
  SweepCell Cell(std::size_t index, bool with_config) const;
  /// The id of the cell at `index`, without building its configuration.
  std::string Id(std::size_t index) const;
  /// The same id as a number (FNV-1a 64 of the configuration's compact text).
  std::uint64_t IdHash(std::size_t index) const;
  Position At(std::size_t index) const;
  /// Why the method of the cell at `index` does not apply to its load, "" when it does.
  const std::string& NotApplicable(std::size_t index) const;
  /// The reasons per method and load (methods × loads; "" where the method applies).
  void SetNotApplicable(std::vector<std::vector<std::string>> reasons) {
    not_applicable_ = std::move(reasons);
  }

  const std::vector<nlohmann::json>& robots() const { return robots_; }
  const std::vector<nlohmann::json>& methods() const { return methods_; }
  const std::vector<std::string>& robot_labels() const { return robot_labels_; }
  const std::vector<std::string>& method_labels() const { return method_labels_; }
  const std::vector<std::string>& load_labels() const { return load_labels_; }
  const std::vector<std::string>& noise_labels() const { return noise_labels_; }
  const std::vector<std::uint64_t>& seeds() const { return seeds_; }

  /// Iterates the cells in grid order, each made with its configuration.
  class Iterator {
   public:
    using value_type = SweepCell;
    using difference_type = std::ptrdiff_t;
    Iterator(const SweepGrid* grid, std::size_t index) : grid_(grid), index_(index) {}
    SweepCell operator*() const { return (*grid_)[index_]; }
    Iterator& operator++() {
      ++index_;
      return *this;
    }
    bool operator==(const Iterator& o) const { return index_ == o.index_; }
    bool operator!=(const Iterator& o) const { return index_ != o.index_; }

   private:
    const SweepGrid* grid_;
    std::size_t index_;
  };
  Iterator begin() const { return {this, 0}; }
  Iterator end() const { return {this, size_}; }

 private:
  std::vector<nlohmann::json> robots_, methods_, loads_, noise_;
  std::vector<std::string> robot_labels_, method_labels_, load_labels_, noise_labels_;
  std::vector<std::uint64_t> seeds_;
  nlohmann::json episode_;
  std::size_t size_ = 0;
  /// Per combination, the FNV-1a state after the configuration's compact text up to its seed
  /// (`{"episode":...,"robot":...,"seed":`): the seed's digits and `}` finish the id.
  std::vector<std::uint64_t> id_prefix_;
  std::vector<std::vector<std::string>> not_applicable_;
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
  /// The full grid in its deterministic order, the cells whose method does not apply to their
  /// load included (SweepCell::not_applicable: planned, never run).
  SweepGrid cells;
  /// Those not-applicable cells, in grid order: listed in sweep.json and summary.json.
  std::vector<SweepCell> not_applicable;
};

/// 64-bit FNV-1a of `bytes` (offset basis 0xcbf29ce484222325, prime 0x100000001b3); with
/// `state`, the hash continued from an earlier one: Fnv1a64(b, Fnv1a64(a)) == Fnv1a64(a + b).
std::uint64_t Fnv1a64(std::string_view bytes, std::uint64_t state = 0xcbf29ce484222325ULL);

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

/// The number of cells of `shard` in a grid of `grid_size` cells.
std::size_t ShardSize(std::size_t grid_size, Shard shard);
/// The grid index of the `k`-th cell of `shard` (k < ShardSize).
inline std::size_t ShardCellIndex(Shard shard, std::size_t k) {
  return static_cast<std::size_t>(shard.index) + k * static_cast<std::size_t>(shard.count);
}

/// The cells of `shard`, in grid order, with their configurations.
std::vector<SweepCell> SelectShard(const SweepGrid& cells, Shard shard);

}  // namespace adb::harness
