// Reading and checking a result directory for the report.

#include "report/results.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "common/config_error.h"
#include "common/json_io.h"

namespace adb::report {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// the checks one document gets: required keys with their JSON types
class Checker {
 public:
  explicit Checker(std::vector<std::string>* problems) : problems_(problems) {}

  // true when doc[key] exists and satisfies `ok`; records a problem otherwise
  template <typename Pred>
  bool Need(const json& doc, const std::string& path, const char* key, Pred ok, const char* what) {
    const std::string p = path + "/" + key;
    if (!doc.is_object() || !doc.contains(key)) {
      problems_->push_back(p + ": missing (required)");
      return false;
    }
    if (!ok(doc.at(key))) {
      problems_->push_back(p + ": must be " + what + ", got " + Brief(doc.at(key)));
      return false;
    }
    return true;
  }

  static std::string Brief(const json& v) {
    std::string s = v.dump();
    if (s.size() > 60) s = s.substr(0, 57) + "...";
    return s;
  }

 private:
  std::vector<std::string>* problems_;
};

bool IsObject(const json& v) { return v.is_object(); }
bool IsString(const json& v) { return v.is_string(); }
bool IsInteger(const json& v) { return v.is_number_integer() || v.is_number_unsigned(); }
bool IsNonNegativeInteger(const json& v) { return IsInteger(v) && v.get<long long>() >= 0; }
bool IsStringOrNull(const json& v) { return v.is_string() || v.is_null(); }
bool IsNumberOrNull(const json& v) { return v.is_number() || v.is_null(); }
bool IsArray(const json& v) { return v.is_array(); }

}  // namespace

std::vector<std::string> ValidateCell(const json& cell) {
  std::vector<std::string> problems;
  Checker c(&problems);
  if (!cell.is_object()) return {"/: must be an object"};
  if (c.Need(cell, "", "schema_version", IsInteger, "an integer") &&
      cell.at("schema_version").get<long long>() != 1) {
    problems.push_back("/schema_version: " + cell.at("schema_version").dump() +
                       " is not supported (this adaptbench reads version 1)");
  }
  if (c.Need(cell, "", "id", IsString, "a string")) {
    const std::string id = cell.at("id").get<std::string>();
    if (id.size() != 16 || id.find_first_not_of("0123456789abcdef") != std::string::npos) {
      problems.push_back("/id: must be 16 lowercase hex digits, got \"" + id + "\"");
    }
  }
  if (c.Need(cell, "", "labels", IsObject, "an object")) {
    for (const char* k : {"robot", "method", "load", "noise"}) {
      c.Need(cell.at("labels"), "/labels", k, IsString, "a string");
    }
  }
  c.Need(cell, "", "seed", IsNonNegativeInteger, "a non-negative integer");
  if (c.Need(cell, "", "config", IsObject, "an object")) {
    for (const char* k : {"robot", "method", "load", "noise", "episode"}) {
      c.Need(cell.at("config"), "/config", k, IsObject, "an object");
    }
  }
  const bool status_ok = c.Need(cell, "", "status", [](const json& v) {
    return v.is_string() && (v == "ok" || v == "diverged" || v == "failed");
  }, "one of \"ok\", \"diverged\", \"failed\"");
  if (c.Need(cell, "", "error", IsStringOrNull, "a string or null") && status_ok) {
    const bool ok = cell.at("status") == "ok";
    if (ok != cell.at("error").is_null()) {
      problems.push_back(std::string("/error: must be ") +
                         (ok ? "null when status is \"ok\"" : "a string when status is not \"ok\""));
    }
  }
  if (c.Need(cell, "", "metrics", IsObject, "an object")) {
    const json& m = cell.at("metrics");
    if (m.contains("summary")) {
      if (!m.at("summary").is_object()) {
        problems.push_back("/metrics/summary: must be an object, got " + Checker::Brief(m.at("summary")));
      } else {
        for (const auto& [k, v] : m.at("summary").items()) {
          if (!IsNumberOrNull(v)) {
            problems.push_back("/metrics/summary/" + k + ": must be a number or null, got " +
                               Checker::Brief(v));
          }
        }
      }
    }
    for (const char* k : {"per_iteration", "segments"}) {
      if (m.contains(k) && !m.at(k).is_array()) {
        problems.push_back(std::string("/metrics/") + k + ": must be an array");
      }
    }
  }
  if (c.Need(cell, "", "series", IsObject, "an object")) {
    const json& s = cell.at("series");
    if (s.contains("t") && !s.at("t").is_array()) problems.push_back("/series/t: must be an array");
  }
  c.Need(cell, "", "timing", IsObject, "an object");
  if (c.Need(cell, "", "meta", IsObject, "an object")) {
    const json& m = cell.at("meta");
    for (const char* k : {"adaptbench_version", "compiler", "cxx_flags", "build_type", "start_time"}) {
      c.Need(m, "/meta", k, IsString, "a string");
    }
    c.Need(m, "/meta", "git", IsObject, "an object");
    c.Need(m, "/meta", "host", IsStringOrNull, "a string or null");
    c.Need(m, "/meta", "duration_s", [](const json& v) { return v.is_number() && v.get<double>() >= 0; },
           "a non-negative number");
  }
  if (cell.contains("snapshots")) {
    if (!cell.at("snapshots").is_array()) {
      problems.push_back("/snapshots: must be an array");
    } else {
      for (std::size_t i = 0; i < cell.at("snapshots").size(); ++i) {
        c.Need(cell.at("snapshots")[i], "/snapshots/" + std::to_string(i), "file", IsString,
               "a string");
      }
    }
  }
  if (cell.contains("filmstrip") && !IsStringOrNull(cell.at("filmstrip"))) {
    problems.push_back("/filmstrip: must be a string");
  }
  return problems;
}

Results ReadResults(const fs::path& dir, bool allow_invalid) {
  if (!fs::is_directory(dir)) {
    throw ConfigError(dir.string(), "", "not a result directory (no such directory)");
  }
  Results r;
  r.dir = dir;
  const fs::path summary_file = dir / "summary.json";
  if (!fs::is_regular_file(summary_file)) {
    throw ConfigError(summary_file.string(), "",
                      "missing: not a result directory of 'adaptbench run' or 'merge'");
  }
  r.summary = ReadJsonFile(summary_file);
  {
    std::vector<std::string> problems;
    Checker c(&problems);
    c.Need(r.summary, "", "schema_version", IsInteger, "an integer");
    if (c.Need(r.summary, "", "groups", IsArray, "an array")) {
      for (std::size_t i = 0; i < r.summary.at("groups").size(); ++i) {
        const json& g = r.summary.at("groups")[i];
        const std::string p = "/groups/" + std::to_string(i);
        for (const char* k : {"robot", "method", "load", "noise"}) c.Need(g, p, k, IsString, "a string");
        if (c.Need(g, p, "metrics", IsObject, "an object")) {
          for (const auto& [name, m] : g.at("metrics").items()) {
            const std::string mp = p + "/metrics/" + name;
            c.Need(m, mp, "mean", IsNumberOrNull, "a number or null");
            c.Need(m, mp, "n", IsNonNegativeInteger, "a non-negative integer");
            if (m.is_object() && m.contains("ci95") &&
                !(m.at("ci95").is_null() ||
                  (m.at("ci95").is_array() && m.at("ci95").size() == 2))) {
              problems.push_back(mp + "/ci95: must be [low, high] or null");
            }
          }
        }
      }
    }
    if (!problems.empty()) throw ConfigError(summary_file.string(), problems.front(), "invalid summary");
    r.schema_version = r.summary.at("schema_version").get<int>();
    if (r.schema_version != 1) {
      throw ConfigError(summary_file.string(), "/schema_version",
                        std::to_string(r.schema_version) +
                            " is not supported (this adaptbench reads version 1)");
    }
  }
  if (fs::is_regular_file(dir / "sweep.json")) r.sweep = ReadJsonFile(dir / "sweep.json");
  // the sweep's name: summary.json, else sweep.json, else the merged sweeps' names
  if (r.summary.contains("sweep") && r.summary.at("sweep").is_string()) {
    r.sweep_name = r.summary.at("sweep").get<std::string>();
  } else if (r.sweep.is_object() && r.sweep.contains("sweep") && r.sweep.at("sweep").is_object()) {
    r.sweep_name = r.sweep.at("sweep").value("name", std::string());
  }
  if (r.sweep_name.empty() && r.sweep.is_object() && r.sweep.contains("merged_from") &&
      r.sweep.at("merged_from").is_array()) {
    std::set<std::string> names;
    for (const json& m : r.sweep.at("merged_from")) {
      if (m.is_object() && m.contains("sweep") && m.at("sweep").is_object()) {
        names.insert(m.at("sweep").value("name", std::string()));
      } else if (m.is_object() && m.contains("name") && m.at("name").is_string()) {
        names.insert(m.at("name").get<std::string>());
      }
    }
    for (const std::string& n : names) r.sweep_name += (r.sweep_name.empty() ? "" : "+") + n;
  }

  // the cell files: every *.json under cells/, in sweep order where sweep.json lists them
  const fs::path cells_dir = dir / "cells";
  if (!fs::is_directory(cells_dir)) {
    throw ConfigError(cells_dir.string(), "", "missing: the result directory has no cells/");
  }
  std::vector<fs::path> files;
  for (const fs::directory_entry& e : fs::directory_iterator(cells_dir)) {
    if (e.is_regular_file() && e.path().extension() == ".json") files.push_back(e.path());
  }
  std::map<std::string, int> order;
  if (r.sweep.is_object() && r.sweep.contains("cells") && r.sweep.at("cells").is_array()) {
    for (const json& id : r.sweep.at("cells")) {
      if (id.is_string()) order.emplace(id.get<std::string>(), static_cast<int>(order.size()));
    }
  }
  std::sort(files.begin(), files.end(), [&](const fs::path& a, const fs::path& b) {
    const auto ia = order.find(a.stem().string());
    const auto ib = order.find(b.stem().string());
    const int ka = ia == order.end() ? 1 << 30 : ia->second;
    const int kb = ib == order.end() ? 1 << 30 : ib->second;
    return ka != kb ? ka < kb : a < b;
  });
  std::set<std::string> present;
  for (const fs::path& f : files) {
    std::vector<std::string> problems;
    json cell;
    try {
      cell = ReadJsonFile(f);
      problems = ValidateCell(cell);
    } catch (const ConfigError& e) {
      problems.push_back(e.what());
    }
    if (problems.empty() && cell.at("id").get<std::string>() != f.stem().string()) {
      problems.push_back("/id: \"" + cell.at("id").get<std::string>() +
                         "\" does not match the file name");
    }
    if (!problems.empty()) {
      std::string msg = problems.front();
      if (problems.size() > 1) msg += " (and " + std::to_string(problems.size() - 1) + " more)";
      if (!allow_invalid) {
        throw ConfigError(f.string(), problems.front(),
                          "invalid cell file" +
                              (problems.size() > 1
                                   ? " (and " + std::to_string(problems.size() - 1) + " more problems)"
                                   : std::string()) +
                              "; --allow-invalid writes a report that lists such cells");
      }
      r.unreadable.push_back({f.string(), msg});
      continue;
    }
    present.insert(f.stem().string());
    r.cells.push_back(std::move(cell));
  }
  // cells the sweep lists but no file holds
  for (const auto& [id, index] : order) {
    (void)index;
    if (present.count(id) != 0) continue;
    const bool unreadable = std::any_of(r.unreadable.begin(), r.unreadable.end(), [&](const UnreadableCell& u) {
      return fs::path(u.file).stem().string() == id;
    });
    if (unreadable) continue;
    const std::string file = (cells_dir / (id + ".json")).string();
    if (!allow_invalid) {
      throw ConfigError(file, "", "missing: sweep.json lists this cell but it has no file (an "
                                  "unfinished run? --allow-invalid writes a report that lists it)");
    }
    r.unreadable.push_back({file, "missing: listed in sweep.json, no file (not run or lost)"});
  }
  if (r.cells.empty() && r.unreadable.empty()) {
    throw ConfigError(cells_dir.string(), "", "no cell files");
  }
  return r;
}

}  // namespace adb::report
