#include "results/result_dir.h"

#include <algorithm>
#include <map>
#include <optional>
#include <set>
#include <tuple>
#include <utility>

#include "common/config_error.h"
#include "common/json_io.h"
#include "results/summary.h"

namespace adb::results {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// the message of a ConfigError without its "file: path: " prefix
std::string MessageOf(const ConfigError& e) {
  std::string m = e.what();
  if (!e.file().empty() && m.rfind(e.file() + ": ", 0) == 0) m = m.substr(e.file().size() + 2);
  if (!e.path().empty() && m.rfind(e.path() + ": ", 0) == 0) m = m.substr(e.path().size() + 2);
  return m;
}

bool IsVersionError(const ConfigError& e) { return e.path() == "/schema_version"; }

// a value for a message: short JSON
std::string Brief(const json& v) {
  std::string s = v.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

// the first difference of stored JSON `a` from derived `b` below `path`: (path, what), numbers
// exactly, keys `a` lacks skipped
std::optional<std::pair<std::string, std::string>> FirstDifference(const json& a, const json& b,
                                                                   const std::string& path) {
  if (a.is_number() && b.is_number()) {
    if (a.get<double>() == b.get<double>()) return std::nullopt;
  } else if (a.is_object() && b.is_object()) {
    // what the stored summary states must be what the cells give; what it leaves out (a
    // summary of fewer fields) states nothing
    for (const auto& [k, v] : a.items()) {
      if (!b.contains(k))
        return std::pair{path + "/" + k, "is " + Brief(v) + ", the cells have none"};
      if (auto d = FirstDifference(v, b.at(k), path + "/" + k)) return d;
    }
    return std::nullopt;
  } else if (a.is_array() && b.is_array()) {
    if (a.size() != b.size()) {
      return std::pair{path, "has " + std::to_string(a.size()) + " entries, the cells give " +
                                 std::to_string(b.size())};
    }
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (auto d = FirstDifference(a[i], b[i], path + "/" + std::to_string(i))) return d;
    }
    return std::nullopt;
  } else if (a == b) {
    return std::nullopt;
  }
  return std::pair{path, "is " + Brief(a) + ", the cells give " + Brief(b)};
}

// a summary whose lists are keyed: groups by their labels, cell lists by id, so that the
// path of a difference names the group ("/groups/arm3 lwpr static_1kg 0/metrics/...")
json Canonical(json s) {
  auto key_by = [&](const char* list, auto key) {
    if (!s.contains(list) || !s[list].is_array()) return;
    json keyed = json::object();
    for (json& e : s[list]) {
      std::string k = key(e);
      while (keyed.contains(k)) k += "'";  // the same labels twice: kept apart
      keyed[k] = std::move(e);
    }
    s[list] = std::move(keyed);
  };
  auto str = [](const json& e, const char* k) {
    const json v = e.is_object() ? e.value(k, json()) : json();
    return v.is_string() ? v.get<std::string>() : v.dump();
  };
  auto labels = [&](const json& g) {
    return str(g, "robot") + " " + str(g, "method") + " " + str(g, "load") + " " + str(g, "noise");
  };
  auto id = [&](const json& c) { return str(c, "id"); };
  key_by("groups", labels);
  key_by("not_applicable", labels);
  key_by("failed_cells", id);
  key_by("diverged_cells", id);
  return s;
}

// summary.json against what the cells give: an error (or with allow_invalid a problem listed);
// the summary read is then the derived one
void CheckSummary(ResultDir* r, const ReadOptions& options) {
  const std::string file = (r->dir / "summary.json").string();
  const json sweep_name = r->summary->sweep, sweep_id = r->summary->sweep_id;
  SummaryDocument derived = DeriveSummary(*r, sweep_name, sweep_id);
  json derived_json = derived.ToJson();
  std::optional<std::pair<std::string, std::string>> diff;
  if (r->index && !r->index->sweep_id.is_null() && !sweep_id.is_null() &&
      r->index->sweep_id != sweep_id) {
    diff = std::pair{std::string("/sweep_id"),
                     "is " + Brief(sweep_id) + ", sweep.json says " + Brief(r->index->sweep_id)};
  }
  if (!diff) diff = SummaryDifference(r->summary_json, derived_json);
  if (diff) {
    const std::string what = diff->second +
                             " (a summary edited, copied from another run or left by a deleted "
                             "cell; every number is taken from the cells)";
    if (!options.allow_invalid) {
      throw ConfigError(file, diff->first,
                        "disagrees with the cells: " + what +
                            "; --allow-invalid reads the cells and lists the disagreement");
    }
    r->summary_problems.push_back(file + ": " + diff->first +
                                  ": disagrees with the cells: " + what);
  }
  r->summary = std::move(derived);
  r->summary_json = std::move(derived_json);
}

}  // namespace

SummaryDocument DeriveSummary(ResultDir& dir, const json& sweep_name, const json& sweep_id) {
  // Summarize takes contiguous documents: copies would double the memory, so the documents
  // are moved out and back
  std::vector<CellFile>& cells = dir.cells;
  std::vector<CellDocument> docs;
  docs.reserve(cells.size());
  for (CellFile& c : cells) docs.push_back(std::move(c.doc));
  SummaryDocument s;
  try {
    s = Summarize(docs, sweep_name, sweep_id);
  } catch (...) {
    for (std::size_t i = 0; i < cells.size(); ++i) cells[i].doc = std::move(docs[i]);
    throw;
  }
  for (std::size_t i = 0; i < cells.size(); ++i) cells[i].doc = std::move(docs[i]);
  if (dir.index) s.not_applicable = NotApplicableGroups(dir.index->not_applicable);
  return s;
}

std::optional<std::pair<std::string, std::string>> SummaryDifference(const json& stored,
                                                                     const json& derived) {
  return FirstDifference(Canonical(stored), Canonical(derived), "");
}

bool HoldsResults(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return false;
  if (fs::exists(dir / "sweep.json", ec) || fs::exists(dir / "summary.json", ec)) return true;
  if (!fs::is_directory(dir / "cells", ec)) return false;
  for (const fs::directory_entry& e : fs::directory_iterator(dir / "cells", ec)) {
    if (e.path().extension() == ".json") return true;
  }
  return false;
}

void CheckNotResultFile(const fs::path& out, const std::string& option) {
  std::error_code ec;
  const fs::path abs = fs::weakly_canonical(fs::absolute(out, ec), ec);
  if (HoldsResults(abs)) {
    throw ConfigError("", option, out.string() + " is a result directory: write elsewhere");
  }
  static const std::set<std::string> kOwn = {"sweep.json",         "summary.json",
                                             "results.sqlite",     "results.sqlite-wal",
                                             "results.sqlite-shm", ".adaptbench.lock"};
  static const std::set<std::string> kOwnDirs = {"cells", "snapshots", "set_aside"};
  fs::path child = abs;
  for (fs::path p = abs.parent_path(); !p.empty(); child = p, p = p.parent_path()) {
    if (HoldsResults(p)) {
      const std::string name = child.filename().string();
      if ((child == abs && kOwn.count(name) > 0) || kOwnDirs.count(name) > 0) {
        throw ConfigError("", option,
                          out.string() + " is a file of the result directory " + p.string() +
                              ": write elsewhere");
      }
    }
    if (p == p.parent_path()) break;
  }
}

CellDocument ReadCellFile(const fs::path& file) {
  return CellDocument::FromJson(ReadJsonFile(file), file.string());
}

SweepIndex ReadSweepIndexFile(const fs::path& file) {
  return SweepIndex::FromJson(ReadJsonFile(file), file.string());
}

ResultDir ReadResultDir(const fs::path& dir, const ReadOptions& options) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw ConfigError(dir.string(), "", "no such result directory");
  }
  ResultDir r;
  r.dir = dir;

  // sweep.json and summary.json
  const fs::path index_file = dir / "sweep.json";
  if (fs::is_regular_file(index_file, ec)) {
    r.index_json = ReadJsonFile(index_file);
    r.index = SweepIndex::FromJson(r.index_json, index_file.string());
  } else if (options.require_index || options.listed_only) {
    throw ConfigError(index_file.string(), "",
                      "missing: not a result directory of 'adaptbench run' or 'adaptbench merge'");
  }
  const fs::path summary_file = dir / "summary.json";
  if (fs::is_regular_file(summary_file, ec)) {
    r.summary_json = ReadJsonFile(summary_file);
    r.summary = SummaryDocument::FromJson(r.summary_json, summary_file.string());
  } else if (options.require_summary) {
    throw ConfigError(summary_file.string(), "",
                      "missing: not a result directory of 'adaptbench run' or 'adaptbench merge'");
  }
  // the sweep's name: summary.json, else sweep.json, else the merged sweeps' names
  if (r.summary && r.summary->sweep.is_string()) r.sweep_name = r.summary->sweep.get<std::string>();
  if (r.sweep_name.empty() && r.index) r.sweep_name = r.index->SweepName();

  // the cell files, in sweep order where sweep.json lists them
  const fs::path cells_dir = dir / "cells";
  if (!fs::is_directory(cells_dir, ec)) {
    throw ConfigError(cells_dir.string(), "", "missing: the result directory has no cells/");
  }
  std::map<std::string, int> order;
  if (r.index) {
    for (const std::string& id : r.index->cells) {
      order.emplace(id, static_cast<int>(order.size()));
    }
  }
  std::vector<fs::path> files;
  // a file sweep.json does not list (or no <id>.json, no <id>.series) is foreign: named, never
  // read; a series file is read through its cell
  for (const fs::directory_entry& e : fs::directory_iterator(cells_dir)) {
    const std::string name = e.path().filename().string();
    if (name.empty() || name[0] == '.') continue;  // a temporary file of an atomic write
    const bool regular = e.is_regular_file();
    const bool listed = !r.index || order.count(e.path().stem().string()) > 0;
    if (regular && e.path().extension() == ".series" && listed &&
        (r.index || fs::is_regular_file(fs::path(e.path()).replace_extension(".json"), ec))) {
      continue;
    }
    const bool json_file = regular && e.path().extension() == ".json";
    if (!json_file || !listed) {
      r.foreign.push_back(e.path());
    } else if (!options.listed_only) {
      files.push_back(e.path());
    }
  }
  std::sort(r.foreign.begin(), r.foreign.end());
  if (options.listed_only) {
    for (const std::string& id : r.index->cells) {
      if (fs::is_regular_file(cells_dir / (id + ".json"), ec)) {
        files.push_back(cells_dir / (id + ".json"));
      }
    }
  }
  std::sort(files.begin(), files.end(), [&](const fs::path& a, const fs::path& b) {
    const auto ia = order.find(a.stem().string());
    const auto ib = order.find(b.stem().string());
    const int ka = ia == order.end() ? 1 << 30 : ia->second;
    const int kb = ib == order.end() ? 1 << 30 : ib->second;
    return ka != kb ? ka < kb : a < b;
  });
  std::set<std::string> present, unusable;
  std::map<std::string, std::string> by_labels;  // labels and seed -> file
  for (const fs::path& f : files) {
    const std::string file = f.string();
    try {
      CellDocument doc = ReadCellFile(f);
      if (doc.id != f.stem().string()) {
        throw ConfigError(file, "/id", "\"" + doc.id + "\" does not match the file name");
      }
      const std::string key = doc.labels.robot + "\n" + doc.labels.method + "\n" + doc.labels.load +
                              "\n" + doc.labels.noise + "\n" + std::to_string(doc.seed);
      const auto [it, inserted] = by_labels.emplace(key, file);
      if (!inserted) {
        throw ConfigError(file, "/seed",
                          "has the labels and seed " + std::to_string(doc.seed) + " of " +
                              it->second + "; the summary could not tell them apart");
      }
      present.insert(f.stem().string());
      r.cells.push_back({f, std::move(doc)});
    } catch (const ConfigError& e) {
      if (IsVersionError(e)) throw;
      if (!options.allow_invalid) {
        throw ConfigError(e.file(), e.path(), MessageOf(e) + options.invalid_hint);
      }
      unusable.insert(f.stem().string());
      r.unreadable.push_back(
          {file, e.path().empty() ? MessageOf(e) : e.path() + ": " + MessageOf(e)});
    }
  }
  // cells the sweep lists but no file holds: still to run when an interrupted run said so,
  // else missing
  if (r.index) {
    const std::set<std::string> not_run(r.index->not_run.begin(), r.index->not_run.end());
    for (const std::string& id : r.index->cells) {
      if (present.count(id) != 0 || unusable.count(id) != 0) continue;
      if (not_run.count(id) != 0) {
        r.not_run.push_back(id);
        continue;
      }
      const std::string file = (cells_dir / (id + ".json")).string();
      if (!options.allow_invalid) {
        throw ConfigError(
            file, "",
            "missing: sweep.json lists this cell but it has no file" + options.missing_hint);
      }
      r.unreadable.push_back({file, "missing: listed in sweep.json, no file (not run or lost)"});
    }
  }
  if (r.summary && options.verify_summary) CheckSummary(&r, options);
  return r;
}

}  // namespace adb::results
