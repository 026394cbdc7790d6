#include "harness/sweep_config.h"

#include <algorithm>
#include <charconv>
#include <cinttypes>
#include <cstdio>
#include <map>
#include <set>
#include <utility>

#include "common/check.h"
#include "common/config_error.h"
#include "common/json_io.h"
#include "harness/load_schedule.h"
#include "harness/snapshots.h"

namespace adb::harness {
namespace {

using nlohmann::json;

// the path of element i of an axis: "robots[2]"
std::string Elem(const std::string& axis, std::size_t i) {
  return axis + "[" + std::to_string(i) + "]";
}

std::string JoinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) {
    if (!out.empty()) out += ", ";
    out += n;
  }
  return out;
}

// the value as compact JSON, shortened for messages
std::string Show(const json& j) {
  std::string s = j.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

// a top-level axis: a non-empty array
const json& RequireAxis(const json& doc, const std::string& key, const std::string& file) {
  if (!doc.contains(key)) throw ConfigError(file, key, "missing; the sweep must list its " + key);
  const json& axis = doc.at(key);
  if (!axis.is_array()) {
    throw ConfigError(file, key, std::string("must be an array, got ") + axis.type_name());
  }
  if (axis.empty()) throw ConfigError(file, key, "must list at least one entry, got []");
  return axis;
}

// a string field of the top level
std::string OptionalString(const json& doc, const std::string& key, const std::string& file,
                           std::string fallback) {
  if (!doc.contains(key)) return fallback;
  const json& v = doc.at(key);
  if (!v.is_string()) {
    throw ConfigError(file, key, std::string("must be a string, got ") + v.type_name());
  }
  return v.get<std::string>();
}

// a non-negative integer seed value
std::uint64_t SeedValue(const json& v, const std::string& file, const std::string& path) {
  if (v.is_number_unsigned()) return v.get<std::uint64_t>();
  throw ConfigError(file, path, "must be a non-negative integer, got " + Show(v));
}

// the seeds axis: [s0, s1, ...] or {"first": f, "count": n}
std::vector<std::uint64_t> ParseSeeds(const json& doc, const std::string& file) {
  constexpr std::uint64_t kMaxSeeds = 1000000;
  if (!doc.contains("seeds"))
    throw ConfigError(file, "seeds", "missing; the sweep must list its seeds");
  const json& seeds = doc.at("seeds");
  std::vector<std::uint64_t> out;
  if (seeds.is_object()) {
    for (const auto& [key, value] : seeds.items()) {
      if (key != "first" && key != "count") {
        throw ConfigError(file, "seeds." + key, "unknown key; allowed: count, first");
      }
    }
    for (const char* key : {"first", "count"}) {
      if (!seeds.contains(key)) {
        throw ConfigError(file, std::string("seeds.") + key,
                          "missing; a seed range is {\"first\": f, \"count\": n}");
      }
    }
    const std::uint64_t first = SeedValue(seeds.at("first"), file, "seeds.first");
    const std::uint64_t count = SeedValue(seeds.at("count"), file, "seeds.count");
    if (count == 0 || count > kMaxSeeds) {
      throw ConfigError(
          file, "seeds.count",
          "must be in [1, " + std::to_string(kMaxSeeds) + "], got " + std::to_string(count));
    }
    if (first > UINT64_MAX - (count - 1)) {
      throw ConfigError(file, "seeds", "the range overflows 64-bit seeds");
    }
    for (std::uint64_t k = 0; k < count; ++k) out.push_back(first + k);
    return out;
  }
  if (!seeds.is_array()) {
    throw ConfigError(file, "seeds",
                      std::string("must be an array of integers or {\"first\", \"count\"}, got ") +
                          seeds.type_name());
  }
  if (seeds.empty()) throw ConfigError(file, "seeds", "must list at least one entry, got []");
  std::map<std::uint64_t, std::size_t> seen;
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    const std::uint64_t s = SeedValue(seeds[i], file, Elem("seeds", i));
    const auto [it, inserted] = seen.emplace(s, i);
    if (!inserted) {
      throw ConfigError(file, Elem("seeds", i),
                        "duplicate seed " + std::to_string(s) + " (also seeds[" +
                            std::to_string(it->second) + "])");
    }
    out.push_back(s);
  }
  return out;
}

// one method entry: "name" or {"name": ..., "params": {...}, "label": ...} -> {"name", "params",
// "label"}; the label defaults to the name with the parameters given
json ParseMethodEntry(const json& entry, const std::string& file, const std::string& path,
                      const MethodRegistry& registry) {
  std::string name;
  std::string name_path = path;
  json given = json::object();
  std::string label;
  if (entry.is_string()) {
    name = entry.get<std::string>();
  } else if (entry.is_object()) {
    for (const auto& [key, value] : entry.items()) {
      if (key != "name" && key != "params" && key != "label") {
        throw ConfigError(file, path + "." + key, "unknown key; allowed: name, params, label");
      }
    }
    if (entry.contains("label")) {
      const json& l = entry.at("label");
      if (!l.is_string() || l.get<std::string>().empty()) {
        throw ConfigError(
            file, path + ".label",
            "must be a non-empty string (the method's name in results), got " + l.dump());
      }
      label = l.get<std::string>();
    }
    if (!entry.contains("name")) throw ConfigError(file, path + ".name", "missing");
    name_path = path + ".name";
    if (!entry.at("name").is_string()) {
      throw ConfigError(file, name_path,
                        std::string("must be a string, got ") + entry.at("name").type_name());
    }
    name = entry.at("name").get<std::string>();
    if (entry.contains("params")) {
      given = entry.at("params");
      if (!given.is_object()) {
        throw ConfigError(file, path + ".params",
                          std::string("must be an object, got ") + given.type_name());
      }
    }
  } else {
    throw ConfigError(
        file, path,
        std::string("must be a method name or {\"name\", \"params\"}, got ") + entry.type_name());
  }
  const MethodInfo* info = registry.Find(name);
  if (info == nullptr) {
    throw ConfigError(
        file, name_path,
        "unknown method '" + name + "'; known methods: " + JoinNames(registry.Names()));
  }
  json params = registry.ValidateParams(*info, given, file, path);
  if (label.empty()) label = MethodLabel(name, given);
  return json{{"name", name}, {"params", std::move(params)}, {"label", label}};
}

// a negative number in a noise entry, caught before the resolver sees it
void CheckNoiseSigns(const json& entry, const std::string& file, const std::string& path) {
  if (entry.is_number() && entry.get<double>() < 0.0) {
    throw ConfigError(file, path, "must be >= 0, got " + Show(entry));
  }
  if (entry.is_object()) {
    for (const char* key : {"q", "qd", "tau", "qdd_cutoff_hz"}) {
      if (entry.contains(key) && entry.at(key).is_number() && entry.at(key).get<double>() < 0.0) {
        throw ConfigError(file, path + "." + key, "must be >= 0, got " + Show(entry.at(key)));
      }
    }
  }
}

// duplicates and label clashes within one resolved axis
void CheckDistinct(const std::vector<json>& canonical, const std::vector<std::string>& labels,
                   const std::string& axis, const std::string& file) {
  for (std::size_t i = 0; i < canonical.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (canonical[i] == canonical[j]) {
        throw ConfigError(file, Elem(axis, i), "duplicates " + Elem(axis, j));
      }
      if (labels[i] == labels[j]) {
        throw ConfigError(file, Elem(axis, i),
                          "its label '" + labels[i] + "' is also that of " + Elem(axis, j) +
                              "; results could not tell them apart (give one another name)");
      }
    }
  }
}

// the payload-list parameters of a parsed method entry, each payload replaced by its canonical
// object; the same payload twice in one list is an error
void ResolvePayloadParams(const MethodRegistry& registry, const SweepResolvers& resolvers,
                          const std::string& file, const std::string& path,
                          const std::filesystem::path& assets_dir, const std::vector<json>& robots,
                          json* method) {
  if (!resolvers.payload) return;
  const MethodInfo* info = registry.Find(method->at("name").get<std::string>());
  for (const ParamSpec& spec : info->params) {
    if (!spec.payloads || !method->at("params").contains(spec.name)) continue;
    json& list = (*method)["params"][spec.name];
    const std::string where = path + ".params." + spec.name;
    for (std::size_t i = 0; i < list.size(); ++i) {
      list[i] = resolvers.payload(list[i], file, Elem(where, i), assets_dir, robots);
    }
    for (std::size_t i = 0; i < list.size(); ++i) {
      for (std::size_t j = 0; j < i; ++j) {
        json a = list[i], b = list[j];
        a.erase("name");
        b.erase("name");
        if (a == b) {
          throw ConfigError(file, Elem(where, i),
                            "the same payload as " + Elem(where, j) + " ('" +
                                list[j].at("name").get<std::string>() +
                                "'): every entry must be a different load");
        }
      }
    }
  }
}

// runs the cell check of `resolvers`, naming a bad field at the sweep entry the cell's
// configuration took it from: "robot.kp[1]" -> "robots[2].kp[1]"
void CheckCell(const SweepResolvers& resolvers, const json& config, const std::string& file,
               const std::vector<std::pair<std::string, std::string>>& entries) {
  if (!resolvers.cell) return;
  try {
    resolvers.cell(config, file);
  } catch (const ConfigError& e) {
    std::string prefix = e.file().empty() ? "" : e.file() + ": ";
    if (!e.path().empty()) prefix += e.path() + ": ";
    std::string message = e.what();
    if (message.rfind(prefix, 0) == 0) message = message.substr(prefix.size());
    std::string path = e.path();
    for (const auto& [key, entry] : entries) {
      if (path == key || path.rfind(key + ".", 0) == 0 || path.rfind(key + "[", 0) == 0) {
        path = entry + path.substr(key.size());
        break;
      }
    }
    throw ConfigError(file, path, message);
  }
}

// 16 lowercase hex digits
std::string HexId(std::uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016" PRIx64, h);
  return buf;
}

}  // namespace

std::uint64_t Fnv1a64(std::string_view bytes, std::uint64_t state) {
  std::uint64_t h = state;
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  return h;
}

std::string ConfigId(const nlohmann::json& config) { return HexId(Fnv1a64(config.dump())); }

SweepGrid::SweepGrid(std::vector<json> robots, std::vector<std::string> robot_labels,
                     std::vector<json> methods, std::vector<json> loads,
                     std::vector<std::string> load_labels, std::vector<json> noise,
                     std::vector<std::string> noise_labels, std::vector<std::uint64_t> seeds,
                     json episode)
    : robots_(std::move(robots)),
      methods_(std::move(methods)),
      loads_(std::move(loads)),
      noise_(std::move(noise)),
      robot_labels_(std::move(robot_labels)),
      load_labels_(std::move(load_labels)),
      noise_labels_(std::move(noise_labels)),
      seeds_(std::move(seeds)),
      episode_(std::move(episode)) {
  for (const json& m : methods_) method_labels_.push_back(m.at("label").get<std::string>());
  const std::size_t nr = robots_.size(), nm = methods_.size(), nl = loads_.size(),
                    nn = noise_.size();
  size_ = nr * nm * nl * nn * seeds_.size();
  // a configuration's compact text, keys sorted: episode, load, method, noise, robot, seed
  std::vector<std::string> robot_text, method_text, noise_text;
  for (const json& r : robots_) robot_text.push_back(r.dump());
  for (const json& m : methods_) method_text.push_back(m.dump());
  for (const json& n : noise_) noise_text.push_back(n.dump());
  const std::uint64_t h_episode = Fnv1a64("{\"episode\":" + episode_.dump() + ",\"load\":");
  id_prefix_.assign(nr * nm * nl * nn, 0);
  for (std::size_t l = 0; l < nl; ++l) {
    const std::uint64_t h_load = Fnv1a64(loads_[l].dump() + ",\"method\":", h_episode);
    for (std::size_t m = 0; m < nm; ++m) {
      const std::uint64_t h_method = Fnv1a64(method_text[m] + ",\"noise\":", h_load);
      for (std::size_t n = 0; n < nn; ++n) {
        const std::uint64_t h_noise = Fnv1a64(noise_text[n] + ",\"robot\":", h_method);
        for (std::size_t r = 0; r < nr; ++r) {
          id_prefix_[((r * nm + m) * nl + l) * nn + n] =
              Fnv1a64(robot_text[r] + ",\"seed\":", h_noise);
        }
      }
    }
  }
}

const std::string& SweepGrid::NotApplicable(std::size_t index) const {
  static const std::string kApplies;
  if (not_applicable_.empty()) return kApplies;
  const Position p = At(index);
  return not_applicable_.at(p.method).at(p.load);
}

SweepGrid::Position SweepGrid::At(std::size_t index) const {
  ADB_THROW_UNLESS_MSG(index < size_, "SweepGrid: cell " + std::to_string(index) +
                                          " of a grid of " + std::to_string(size_));
  Position p;
  p.seed = index % seeds_.size();
  std::size_t rest = index / seeds_.size();
  p.noise = rest % noise_.size();
  rest /= noise_.size();
  p.load = rest % loads_.size();
  rest /= loads_.size();
  p.method = rest % methods_.size();
  p.robot = rest / methods_.size();
  return p;
}

std::uint64_t SweepGrid::IdHash(std::size_t index) const {
  ADB_THROW_UNLESS_MSG(index < size_, "SweepGrid: cell " + std::to_string(index) +
                                          " of a grid of " + std::to_string(size_));
  // the seed's digits and the closing brace
  char tail[24];
  const int n = std::snprintf(tail, sizeof tail, "%" PRIu64 "}", seeds_[index % seeds_.size()]);
  return Fnv1a64(std::string_view(tail, static_cast<std::size_t>(n)),
                 id_prefix_[CombinationOf(index)]);
}

std::string SweepGrid::Id(std::size_t index) const { return HexId(IdHash(index)); }

SweepCell SweepGrid::Cell(std::size_t index, bool with_config) const {
  const Position p = At(index);
  SweepCell cell;
  cell.spec.id = Id(index);
  if (with_config) {
    cell.spec.config =
        json{{"robot", robots_[p.robot]}, {"method", methods_[p.method]}, {"load", loads_[p.load]},
             {"noise", noise_[p.noise]},  {"seed", seeds_[p.seed]},       {"episode", episode_}};
  }
  cell.labels = {robot_labels_[p.robot], method_labels_[p.method], load_labels_[p.load],
                 noise_labels_[p.noise]};
  cell.method_name = methods_[p.method].at("name").get<std::string>();
  cell.seed = seeds_[p.seed];
  cell.index = static_cast<int>(index);
  if (!not_applicable_.empty()) cell.not_applicable = not_applicable_[p.method][p.load];
  return cell;
}

Sweep ParseSweep(const nlohmann::json& doc, const std::string& file, const MethodRegistry& registry,
                 const SweepResolvers& resolvers, const std::filesystem::path& assets_dir) {
  ADB_THROW_UNLESS_MSG(
      resolvers.robot && resolvers.load && resolvers.noise && resolvers.episode && resolvers.label,
      "ParseSweep: every resolver must be set (see BuiltinSweepResolvers)");
  if (!doc.is_object()) {
    throw ConfigError(file, "",
                      std::string("a sweep must be a JSON object, got ") + doc.type_name());
  }
  // top-level keys
  static const std::set<std::string> kKeys = {"name",    "description", "robots",
                                              "methods", "loads",       "noise",
                                              "seeds",   "episode",     "snapshots"};
  for (const auto& [key, value] : doc.items()) {
    if (kKeys.count(key) == 0) {
      throw ConfigError(file, key,
                        "unknown key; allowed: description, episode, loads, methods, name, noise, "
                        "robots, seeds, snapshots");
    }
  }
  Sweep sweep;
  sweep.file = file;
  const std::string stem = file.empty() ? "sweep" : std::filesystem::path(file).stem().string();
  sweep.name = OptionalString(doc, "name", file, stem);
  sweep.description = OptionalString(doc, "description", file, "");
  const json& robots_in = RequireAxis(doc, "robots", file);
  const json& methods_in = RequireAxis(doc, "methods", file);
  const json& loads_in = RequireAxis(doc, "loads", file);
  const json& noise_in = RequireAxis(doc, "noise", file);
  const std::vector<std::uint64_t> seeds = ParseSeeds(doc, file);

  // robots
  std::vector<json> robots;
  std::vector<std::string> robot_labels;
  for (std::size_t i = 0; i < robots_in.size(); ++i) {
    robots.push_back(resolvers.robot(robots_in[i], file, Elem("robots", i), assets_dir));
    robot_labels.push_back(resolvers.label(robots.back()));
  }
  CheckDistinct(robots, robot_labels, "robots", file);

  // methods
  std::vector<json> methods;
  std::vector<json> method_keys;
  std::vector<std::string> method_labels;
  for (std::size_t i = 0; i < methods_in.size(); ++i) {
    methods.push_back(ParseMethodEntry(methods_in[i], file, Elem("methods", i), registry));
    ResolvePayloadParams(registry, resolvers, file, Elem("methods", i), assets_dir, robots,
                         &methods.back());
    method_keys.push_back(
        json{{"name", methods.back()["name"]}, {"params", methods.back()["params"]}});
    method_labels.push_back(methods.back()["label"].get<std::string>());
  }
  CheckDistinct(method_keys, method_labels, "methods", file);

  // loads, checked against every robot
  std::vector<json> loads;
  std::vector<std::string> load_labels;
  for (std::size_t i = 0; i < loads_in.size(); ++i) {
    loads.push_back(resolvers.load(loads_in[i], file, Elem("loads", i), assets_dir, robots));
    load_labels.push_back(resolvers.label(loads.back()));
  }
  CheckDistinct(loads, load_labels, "loads", file);
  // the method plug-ins decide which loads they apply to: reason[m][l], "" when it does
  std::vector<std::vector<std::string>> not_applicable(methods.size());
  for (std::size_t m = 0; m < methods.size(); ++m) {
    const MethodInfo* info = registry.Find(methods[m].at("name").get<std::string>());
    for (const json& load : loads) {
      not_applicable[m].push_back(
          info->applicability ? info->applicability(methods[m].at("params"), load) : "");
    }
  }

  // noise levels
  std::vector<json> noise;
  std::vector<std::string> noise_labels;
  for (std::size_t i = 0; i < noise_in.size(); ++i) {
    CheckNoiseSigns(noise_in[i], file, Elem("noise", i));
    noise.push_back(resolvers.noise(noise_in[i], file, Elem("noise", i)));
    noise_labels.push_back(resolvers.label(noise.back()));
  }
  CheckDistinct(noise, noise_labels, "noise", file);

  // episode settings
  const json episode = resolvers.episode(
      doc.contains("episode") ? doc.at("episode") : json(nullptr), file, "episode");
  sweep.snapshots = doc.contains("snapshots") ? doc.at("snapshots") : json(nullptr);

  sweep.resolved = json{{"name", sweep.name},
                        {"description", sweep.description},
                        {"robots", robots},
                        {"methods", methods},
                        {"loads", loads},
                        {"noise", noise},
                        {"seeds", seeds},
                        {"episode", episode},
                        {"snapshots", sweep.snapshots}};
  sweep.id = ConfigId(sweep.resolved);

  // the grid: robot-major, seed fastest, generated on demand
  sweep.cells = SweepGrid(robots, robot_labels, methods, loads, load_labels, noise, noise_labels,
                          seeds, episode);
  sweep.cells.SetNotApplicable(not_applicable);
  const SweepGrid& grid = sweep.cells;
  // each configuration but the seed is checked once, with the first seed (seeds are
  // non-negative integers, checked above, and change no other field)
  for (std::size_t k = 0; k < grid.combinations(); ++k) {
    const SweepCell cell = grid[k * seeds.size()];
    const SweepGrid::Position p = grid.At(cell.index);
    if (!cell.not_applicable.empty()) {
      // planned, never run: listed with its seeds
      for (std::size_t i = 0; i < seeds.size(); ++i)
        sweep.not_applicable.push_back(grid.Cell(k * seeds.size() + i, false));
      continue;
    }
    CheckCell(resolvers, cell.spec.config, file,
              {{"robot", Elem("robots", p.robot)},
               {"method", Elem("methods", p.method)},
               {"load", Elem("loads", p.load)},
               {"noise", Elem("noise", p.noise)},
               {"seed", "seeds"},
               {"episode", "episode"}});
  }
  // distinct configurations hash to distinct ids, but for a collision of the 64-bit hash
  std::vector<std::pair<std::uint64_t, std::size_t>> ids(grid.size());
  for (std::size_t i = 0; i < grid.size(); ++i) ids[i] = {grid.IdHash(i), i};
  std::sort(ids.begin(), ids.end());
  for (std::size_t k = 1; k < ids.size(); ++k) {
    if (ids[k].first != ids[k - 1].first) continue;
    throw ConfigError(file, "",
                      "cells " + std::to_string(ids[k - 1].second) + " and " +
                          std::to_string(ids[k].second) + " have the same id " +
                          HexId(ids[k].first));
  }
  if (!sweep.snapshots.is_null())
    ParseSnapshotSettings(sweep.snapshots, file, "snapshots", sweep.cells);
  return sweep;
}

Sweep LoadSweepFile(const std::filesystem::path& file, const MethodRegistry& registry,
                    const SweepResolvers& resolvers, const std::filesystem::path& assets_dir) {
  const json doc = ReadJsonFile(file);
  return ParseSweep(doc, file.string(), registry, resolvers, assets_dir);
}

Shard ParseShard(const std::string& text) {
  const std::size_t slash = text.find('/');
  auto parse = [&](std::string_view s, int* out) {
    if (s.empty()) return false;
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), *out);
    return ec == std::errc() && ptr == s.data() + s.size();
  };
  Shard shard;
  if (slash == std::string::npos || !parse(std::string_view(text).substr(0, slash), &shard.index) ||
      !parse(std::string_view(text).substr(slash + 1), &shard.count) || shard.count < 1 ||
      shard.index < 0 || shard.index >= shard.count) {
    throw ConfigError("", "--shard", "must be i/N with 0 <= i < N, got '" + text + "'");
  }
  return shard;
}

std::size_t ShardSize(std::size_t grid_size, Shard shard) {
  const auto index = static_cast<std::size_t>(shard.index);
  const auto count = static_cast<std::size_t>(shard.count);
  return grid_size <= index ? 0 : (grid_size - index + count - 1) / count;
}

std::vector<SweepCell> SelectShard(const SweepGrid& cells, Shard shard) {
  std::vector<SweepCell> out;
  const std::size_t n = ShardSize(cells.size(), shard);
  out.reserve(n);
  for (std::size_t k = 0; k < n; ++k) out.push_back(cells[ShardCellIndex(shard, k)]);
  return out;
}

}  // namespace adb::harness
