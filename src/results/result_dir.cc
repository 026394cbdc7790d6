#include "results/result_dir.h"

#include <algorithm>
#include <map>
#include <set>

#include "common/config_error.h"
#include "common/json_io.h"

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

}  // namespace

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
  if (options.listed_only) {
    for (const std::string& id : r.index->cells) {
      if (fs::is_regular_file(cells_dir / (id + ".json"), ec)) {
        files.push_back(cells_dir / (id + ".json"));
      }
    }
  } else {
    for (const fs::directory_entry& e : fs::directory_iterator(cells_dir)) {
      const std::string name = e.path().filename().string();
      if (e.is_regular_file() && e.path().extension() == ".json" && name[0] != '.') {
        files.push_back(e.path());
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
  return r;
}

}  // namespace adb::results
