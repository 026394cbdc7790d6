#include "results/document.h"

#include <set>

#include "common/config_error.h"

namespace adb::results {
namespace {

using nlohmann::json;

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

// "/a/b: what" -> "/a/b"
std::string PathOf(const std::string& problem) { return problem.substr(0, problem.find(": ")); }
std::string MessageOf(const std::string& problem) {
  const std::size_t colon = problem.find(": ");
  return colon == std::string::npos ? problem : problem.substr(colon + 2);
}

json LabelsJson(const CellLabels& l) {
  return {{"robot", l.robot}, {"method", l.method}, {"load", l.load}, {"noise", l.noise}};
}

CellLabels LabelsOf(const json& l) {
  return {l.at("robot").get<std::string>(), l.at("method").get<std::string>(),
          l.at("load").get<std::string>(), l.at("noise").get<std::string>()};
}

json ErrorJson(const std::optional<std::string>& e) { return e ? json(*e) : json(nullptr); }

}  // namespace

std::optional<std::string> SchemaVersionProblem(const json& doc) {
  if (!doc.is_object() || !doc.contains("schema_version")) {
    return std::string("/schema_version: missing (required)");
  }
  const json& v = doc.at("schema_version");
  if (IsInteger(v) && v.get<long long>() == kSchemaVersion) return std::nullopt;
  return "/schema_version: " + Checker::Brief(v) + " is not supported (this adaptbench reads " +
         "version " + std::to_string(kSchemaVersion) + ")";
}

void CheckSchemaVersion(const json& doc, const std::string& file) {
  if (const auto problem = SchemaVersionProblem(doc)) {
    throw ConfigError(file, PathOf(*problem), MessageOf(*problem));
  }
}

// --- cells --------------------------------------------------------------------------------

std::vector<std::string> ValidateCell(const json& cell) {
  std::vector<std::string> problems;
  Checker c(&problems);
  if (!cell.is_object()) return {"/: must be an object"};
  if (c.Need(cell, "", "schema_version", IsInteger, "an integer")) {
    if (const auto problem = SchemaVersionProblem(cell)) problems.push_back(*problem);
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
  const bool status_ok = c.Need(
      cell, "", "status",
      [](const json& v) {
        return v.is_string() && (v == "ok" || v == "diverged" || v == "failed");
      },
      "one of \"ok\", \"diverged\", \"failed\"");
  if (c.Need(cell, "", "error", IsStringOrNull, "a string or null") && status_ok) {
    const bool ok = cell.at("status") == "ok";
    if (ok != cell.at("error").is_null()) {
      problems.push_back(
          std::string("/error: must be ") +
          (ok ? "null when status is \"ok\"" : "a string when status is not \"ok\""));
    }
  }
  if (c.Need(cell, "", "metrics", IsObject, "an object")) {
    const json& m = cell.at("metrics");
    if (m.contains("summary")) {
      if (!m.at("summary").is_object()) {
        problems.push_back("/metrics/summary: must be an object, got " +
                           Checker::Brief(m.at("summary")));
      } else {
        for (const auto& [k, v] : m.at("summary").items()) {
          if (!IsNumberOrNull(v)) {
            problems.push_back("/metrics/summary/" + k + ": must be a number or null, got " +
                               Checker::Brief(v));
          }
        }
      }
    } else if (status_ok && cell.at("status") == "ok") {
      problems.push_back("/metrics/summary: missing (required for an ok cell)");
    }
    for (const char* k : {"per_iteration", "segments"}) {
      if (m.contains(k) && !m.at(k).is_array()) {
        problems.push_back(std::string("/metrics/") + k + ": must be an array");
      }
    }
    if (m.contains("estimates") && !m.at("estimates").is_object()) {
      problems.push_back("/metrics/estimates: must be an object, got " +
                         Checker::Brief(m.at("estimates")));
    }
  }
  if (cell.contains("series_file")) {
    const json& f = cell.at("series_file");
    if (c.Need(cell, "", "series_file", IsObject, "an object")) {
      if (c.Need(f, "/series_file", "name", IsString, "a string")) {
        const std::string name = f.at("name").get<std::string>();
        if (name.empty() || name.find('/') != std::string::npos || name[0] == '.') {
          problems.push_back("/series_file/name: must be a file name in cells/, got \"" + name +
                             "\"");
        }
      }
      c.Need(f, "/series_file", "bytes", IsNonNegativeInteger, "a non-negative integer");
      c.Need(
          f, "/series_file", "crc32",
          [](const json& v) {
            return v.is_string() && v.get<std::string>().size() == 8 &&
                   v.get<std::string>().find_first_not_of("0123456789abcdef") == std::string::npos;
          },
          "8 lowercase hex digits");
    }
    if (cell.contains("series")) {
      problems.push_back("/series: must be absent when the cell names a series_file");
    }
  } else if (c.Need(cell, "", "series", IsObject, "an object")) {
    const json& s = cell.at("series");
    if (s.contains("t") && !s.at("t").is_array()) problems.push_back("/series/t: must be an array");
  }
  c.Need(cell, "", "timing", IsObject, "an object");
  if (cell.contains("costs") && !cell.at("costs").is_null()) {
    const json& k = cell.at("costs");
    if (!k.is_object()) {
      problems.push_back("/costs: must be an object or null, got " + Checker::Brief(k));
    } else {
      const auto non_negative = [](const json& v) { return v.is_number() && v.get<double>() >= 0; };
      for (const char* key : {"models", "parameters"}) {
        c.Need(k, "/costs", key, non_negative, "a non-negative number");
      }
      for (const char* key : {"labeled", "online", "privileged"}) {
        c.Need(
            k, "/costs", key, [](const json& v) { return v.is_boolean(); }, "a boolean");
      }
      // written since the bounds are decided from the cells (optional in older cells)
      if (k.contains("privileged_by") && !k.at("privileged_by").is_string() &&
          !k.at("privileged_by").is_null()) {
        problems.push_back("/costs/privileged_by: must be a string or null, got " +
                           Checker::Brief(k.at("privileged_by")));
      }
      if (k.contains("feedback_only") && !k.at("feedback_only").is_boolean()) {
        problems.push_back("/costs/feedback_only: must be a boolean, got " +
                           Checker::Brief(k.at("feedback_only")));
      }
      if (c.Need(k, "/costs", "labeled_data", IsObject, "an object")) {
        for (const char* key : {"periods", "seconds", "conditions"}) {
          c.Need(k.at("labeled_data"), "/costs/labeled_data", key, non_negative,
                 "a non-negative number");
        }
      }
      if (c.Need(k, "/costs", "cpu", IsObject, "an object")) {
        for (const char* key : {"training_s", "test_s", "test_steps", "test_per_step_us"}) {
          c.Need(k.at("cpu"), "/costs/cpu", key, non_negative, "a non-negative number");
        }
      }
    }
  }
  if (c.Need(cell, "", "meta", IsObject, "an object")) {
    const json& m = cell.at("meta");
    for (const char* k :
         {"adaptbench_version", "compiler", "cxx_flags", "build_type", "start_time"}) {
      c.Need(m, "/meta", k, IsString, "a string");
    }
    c.Need(m, "/meta", "git", IsObject, "an object");
    c.Need(m, "/meta", "host", IsStringOrNull, "a string or null");
    c.Need(
        m, "/meta", "duration_s",
        [](const json& v) { return v.is_number() && v.get<double>() >= 0; },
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

json CellDocument::ToJson() const {
  json doc{{"schema_version", schema_version},
           {"id", id},
           {"labels", LabelsJson(labels)},
           {"seed", seed},
           {"config", config},
           {"status", status},
           {"error", ErrorJson(error)},
           {"metrics", metrics},
           {"timing", timing},
           {"meta", meta}};
  if (series_file) {
    doc["series_file"] = {
        {"name", series_file->name}, {"bytes", series_file->bytes}, {"crc32", series_file->crc32}};
  } else {
    doc["series"] = series;
  }
  if (!snapshots.empty()) doc["snapshots"] = snapshots;
  if (!filmstrip.empty()) doc["filmstrip"] = filmstrip;
  if (!costs.is_null()) doc["costs"] = costs;
  return doc;
}

CellDocument CellDocument::FromJson(const json& doc, const std::string& file) {
  const std::vector<std::string> problems = ValidateCell(doc);
  if (!problems.empty()) {
    std::string message = MessageOf(problems.front());
    if (problems.size() > 1) {
      message += " (and " + std::to_string(problems.size() - 1) + " more problems)";
    }
    throw ConfigError(file, PathOf(problems.front()), message);
  }
  CellDocument c;
  c.schema_version = doc.at("schema_version").get<int>();
  c.id = doc.at("id").get<std::string>();
  c.labels = LabelsOf(doc.at("labels"));
  c.seed = doc.at("seed").get<std::uint64_t>();
  c.config = doc.at("config");
  c.status = doc.at("status").get<std::string>();
  if (doc.at("error").is_string()) c.error = doc.at("error").get<std::string>();
  c.metrics = doc.at("metrics");
  if (doc.contains("series_file")) {
    const json& f = doc.at("series_file");
    c.series_file =
        SeriesFileRef{f.at("name").get<std::string>(), f.at("bytes").get<std::uint64_t>(),
                      f.at("crc32").get<std::string>()};
  } else {
    c.series = doc.at("series");
  }
  c.snapshots = doc.value("snapshots", json::array());
  if (doc.contains("filmstrip") && doc.at("filmstrip").is_string()) {
    c.filmstrip = doc.at("filmstrip").get<std::string>();
  }
  c.timing = doc.at("timing");
  c.costs = doc.value("costs", json());
  c.meta = doc.at("meta");
  return c;
}

std::vector<std::string> CellDocument::SnapshotFiles(const std::string& file) const {
  std::vector<std::string> files;
  auto add = [&](const json& f) {
    const std::string rel = f.is_string() ? f.get<std::string>() : std::string();
    if (rel.rfind("snapshots/", 0) != 0 || rel.find("..") != std::string::npos) {
      throw ConfigError(file, "/snapshots", "not a file under snapshots/: " + f.dump());
    }
    files.push_back(rel);
  };
  for (const json& s : snapshots) add(s.is_object() ? s.value("file", json()) : s);
  if (!filmstrip.empty()) add(json(filmstrip));
  return files;
}

// --- summary ------------------------------------------------------------------------------

json SummaryDocument::ToJson() const {
  auto briefs = [](const std::vector<CellBrief>& cells) {
    json out = json::array();
    for (const CellBrief& b : cells) {
      out.push_back({{"id", b.id},
                     {"robot", b.labels.robot},
                     {"method", b.labels.method},
                     {"load", b.labels.load},
                     {"noise", b.labels.noise},
                     {"seed", b.seed},
                     {"error", ErrorJson(b.error)}});
    }
    return out;
  };
  json out_groups = json::array();
  for (const SummaryGroup& g : groups) {
    json metrics_json = json::object();
    for (const auto& [name, m] : g.metrics) {
      const auto opt = [](const std::optional<std::string>& v) {
        return v ? json(*v) : json(nullptr);
      };
      json mj = {{"mean", m.mean ? json(*m.mean) : json(nullptr)},
                 {"std", m.std ? json(*m.std) : json(nullptr)},
                 {"ci95", m.ci95 ? json{m.ci95->first, m.ci95->second} : json(nullptr)},
                 {"ci_method", opt(m.ci_method)},
                 {"n", m.n},
                 {"n_seeds", m.n_seeds},
                 {"n_distinct", m.n_distinct}};
      if (m.ci95) {
        mj["ci_of"] = opt(m.ci_of);
      } else {
        mj["ci_note"] = opt(m.ci_note);
      }
      if (m.resamples > 0) {
        mj["bootstrap"] = {{"resamples", m.resamples}, {"skipped", m.resamples_skipped}};
      }
      metrics_json[name] = std::move(mj);
    }
    out_groups.push_back({{"robot", g.labels.robot},
                          {"method", g.labels.method},
                          {"load", g.labels.load},
                          {"noise", g.labels.noise},
                          {"cells", {{"ok", g.ok}, {"diverged", g.diverged}, {"failed", g.failed}}},
                          {"seeds", g.seeds},
                          {"metrics", metrics_json}});
  }
  json doc{{"schema_version", schema_version},
           {"sweep", sweep},
           {"sweep_id", sweep_id},
           {"counts", {{"total", total}, {"ok", ok}, {"diverged", diverged}, {"failed", failed}}},
           {"failed", briefs(failed_cells)},
           {"diverged", briefs(diverged_cells)},
           {"groups", out_groups}};
  if (!not_applicable.empty()) {
    int cells = 0;
    json na = json::array();
    for (const NotApplicableGroup& g : not_applicable) {
      na.push_back({{"robot", g.labels.robot},
                    {"method", g.labels.method},
                    {"load", g.labels.load},
                    {"noise", g.labels.noise},
                    {"seeds", g.seeds},
                    {"reason", g.reason}});
      cells += static_cast<int>(g.seeds.size());
    }
    doc["counts"]["not_applicable"] = cells;
    doc["not_applicable"] = std::move(na);
  }
  return doc;
}

SummaryDocument SummaryDocument::FromJson(const json& doc, const std::string& file) {
  std::vector<std::string> problems;
  Checker c(&problems);
  if (!doc.is_object()) throw ConfigError(file, "/", "invalid summary: must be an object");
  CheckSchemaVersion(doc, file);
  SummaryDocument s;
  if (c.Need(doc, "", "groups", IsArray, "an array")) {
    for (std::size_t i = 0; i < doc.at("groups").size(); ++i) {
      const json& g = doc.at("groups")[i];
      const std::string p = "/groups/" + std::to_string(i);
      bool labels_ok = true;
      for (const char* k : {"robot", "method", "load", "noise"}) {
        labels_ok = c.Need(g, p, k, IsString, "a string") && labels_ok;
      }
      if (!labels_ok) continue;
      SummaryGroup group;
      group.labels = LabelsOf(g);
      if (g.contains("cells") && g.at("cells").is_object()) {
        const json& cells = g.at("cells");
        group.ok = cells.value("ok", 0);
        group.diverged = cells.value("diverged", 0);
        group.failed = cells.value("failed", 0);
      }
      if (g.contains("seeds") && g.at("seeds").is_array()) {
        for (const json& seed : g.at("seeds")) {
          if (seed.is_number_unsigned()) group.seeds.push_back(seed.get<std::uint64_t>());
        }
      }
      if (c.Need(g, p, "metrics", IsObject, "an object")) {
        for (const auto& [name, m] : g.at("metrics").items()) {
          const std::string mp = p + "/metrics/" + name;
          GroupMetric gm;
          if (c.Need(m, mp, "mean", IsNumberOrNull, "a number or null") &&
              m.at("mean").is_number()) {
            gm.mean = m.at("mean").get<double>();
          }
          if (c.Need(m, mp, "n", IsNonNegativeInteger, "a non-negative integer")) {
            gm.n = m.at("n").get<int>();
          }
          if (m.is_object() && m.contains("std")) {
            gm.std =
                m.at("std").is_number() ? std::optional(m.at("std").get<double>()) : std::nullopt;
          }
          // the interval's method and counts (absent in summaries written before they existed)
          gm.n_seeds = gm.n;
          gm.n_distinct = gm.n;
          if (m.is_object()) {
            for (const auto& [key, field] :
                 {std::pair{"ci_method", &gm.ci_method}, std::pair{"ci_of", &gm.ci_of},
                  std::pair{"ci_note", &gm.ci_note}}) {
              if (m.contains(key) && m.at(key).is_string()) *field = m.at(key).get<std::string>();
            }
            for (const auto& [key, field] :
                 {std::pair{"n_seeds", &gm.n_seeds}, std::pair{"n_distinct", &gm.n_distinct}}) {
              if (m.contains(key) && IsNonNegativeInteger(m.at(key))) *field = m.at(key).get<int>();
            }
            if (m.contains("bootstrap") && m.at("bootstrap").is_object()) {
              gm.resamples = m.at("bootstrap").value("resamples", 0);
              gm.resamples_skipped = m.at("bootstrap").value("skipped", 0);
            }
          }
          if (m.is_object() && m.contains("ci95")) {
            const json& ci = m.at("ci95");
            if (ci.is_array() && ci.size() == 2 && ci[0].is_number() && ci[1].is_number()) {
              gm.ci95 = std::make_pair(ci[0].get<double>(), ci[1].get<double>());
            } else if (!ci.is_null()) {
              problems.push_back(mp + "/ci95: must be [low, high] or null");
            }
          }
          group.metrics[name] = gm;
        }
      }
      s.groups.push_back(std::move(group));
    }
  }
  if (!problems.empty()) throw ConfigError(file, problems.front(), "invalid summary");
  s.schema_version = doc.at("schema_version").get<int>();
  s.sweep = doc.value("sweep", json());
  s.sweep_id = doc.value("sweep_id", json());
  if (doc.contains("counts") && doc.at("counts").is_object()) {
    const json& n = doc.at("counts");
    s.total = n.value("total", 0);
    s.ok = n.value("ok", 0);
    s.diverged = n.value("diverged", 0);
    s.failed = n.value("failed", 0);
  }
  for (const auto& [key, list] :
       {std::pair{"failed", &s.failed_cells}, std::pair{"diverged", &s.diverged_cells}}) {
    if (!doc.contains(key) || !doc.at(key).is_array()) continue;
    for (const json& b : doc.at(key)) {
      if (!b.is_object()) continue;
      CellBrief brief;
      brief.id = b.value("id", std::string());
      brief.labels = {b.value("robot", std::string()), b.value("method", std::string()),
                      b.value("load", std::string()), b.value("noise", std::string())};
      brief.seed = b.value("seed", std::uint64_t{0});
      if (b.value("error", json()).is_string()) brief.error = b.at("error").get<std::string>();
      list->push_back(std::move(brief));
    }
  }
  if (doc.contains("not_applicable")) {
    const json& na = doc.at("not_applicable");
    if (!na.is_array()) throw ConfigError(file, "/not_applicable", "invalid summary: not an array");
    for (std::size_t i = 0; i < na.size(); ++i) {
      const json& g = na[i];
      const std::string p = "/not_applicable/" + std::to_string(i);
      bool ok = true;
      for (const char* k : {"robot", "method", "load", "noise", "reason"}) {
        ok = c.Need(g, p, k, IsString, "a string") && ok;
      }
      ok = c.Need(g, p, "seeds", IsArray, "an array") && ok;
      if (!ok) throw ConfigError(file, problems.front(), "invalid summary");
      NotApplicableGroup group{LabelsOf(g), g.at("reason").get<std::string>(), {}};
      for (const json& seed : g.at("seeds")) {
        if (seed.is_number_unsigned()) group.seeds.push_back(seed.get<std::uint64_t>());
      }
      s.not_applicable.push_back(std::move(group));
    }
  }
  return s;
}

// --- sweep.json ---------------------------------------------------------------------------

json SweepIndex::ToJson() const {
  json doc{{"schema_version", schema_version},
           {"adaptbench_version", adaptbench_version},
           {"file", file},
           {"sweep_id", sweep_id},
           {"sweep", sweep},
           {"grid", grid},
           {"shard", shard},
           {"cells", cells}};
  if (!not_run.empty()) doc["not_run"] = not_run;
  if (!not_applicable.empty()) doc["not_applicable"] = not_applicable;
  if (start_time) doc["start_time"] = *start_time;
  if (!meta.is_null()) doc["meta"] = meta;
  if (!merged_from.is_null()) doc["merged_from"] = merged_from;
  if (!run.is_null()) doc["run"] = run;
  return doc;
}

SweepIndex SweepIndex::FromJson(const json& doc, const std::string& file) {
  if (!doc.is_object()) throw ConfigError(file, "/", "must be an object (a sweep.json)");
  CheckSchemaVersion(doc, file);
  for (const char* key : {"grid", "cells"}) {
    if (!doc.contains(key) || !doc.at(key).is_array()) {
      throw ConfigError(file, std::string("/") + key, "missing or not an array");
    }
  }
  SweepIndex s;
  s.schema_version = doc.at("schema_version").get<int>();
  s.adaptbench_version = doc.value("adaptbench_version", json());
  s.file = doc.value("file", json());
  s.sweep_id = doc.value("sweep_id", json());
  s.sweep = doc.value("sweep", json());
  s.grid = doc.at("grid");
  for (std::size_t i = 0; i < s.grid.size(); ++i) {
    const json& g = s.grid[i];
    if (!g.is_object() || !g.contains("id") || !g.at("id").is_string()) {
      throw ConfigError(file, "/grid/" + std::to_string(i) + "/id", "missing or not a string");
    }
  }
  std::set<std::string> seen;
  for (std::size_t i = 0; i < doc.at("cells").size(); ++i) {
    const json& id = doc.at("cells")[i];
    if (!id.is_string()) {
      throw ConfigError(file, "/cells/" + std::to_string(i), "must be a string, got " + id.dump());
    }
    if (seen.insert(id.get<std::string>()).second) s.cells.push_back(id.get<std::string>());
  }
  if (doc.contains("not_run")) {
    const json& n = doc.at("not_run");
    if (!n.is_array()) throw ConfigError(file, "/not_run", "must be an array of cell ids");
    for (std::size_t i = 0; i < n.size(); ++i) {
      if (!n[i].is_string() || seen.count(n[i].get<std::string>()) == 0) {
        throw ConfigError(file, "/not_run/" + std::to_string(i),
                          "must be the id of a listed cell, got " + n[i].dump());
      }
      s.not_run.push_back(n[i].get<std::string>());
    }
  }
  if (doc.contains("not_applicable")) {
    const json& na = doc.at("not_applicable");
    if (!na.is_array()) throw ConfigError(file, "/not_applicable", "must be an array");
    for (std::size_t i = 0; i < na.size(); ++i) {
      const std::string p = "/not_applicable/" + std::to_string(i);
      for (const char* k : {"id", "robot", "method", "load", "noise", "reason"}) {
        if (!na[i].is_object() || !na[i].contains(k) || !na[i].at(k).is_string()) {
          throw ConfigError(file, p + "/" + k, "missing or not a string");
        }
      }
      if (seen.count(na[i].at("id").get<std::string>()) > 0) {
        throw ConfigError(file, p + "/id",
                          "is also a listed cell: a cell not applicable is never run");
      }
    }
    s.not_applicable = na;
  }
  s.shard = doc.value("shard", json());
  if (doc.contains("start_time") && doc.at("start_time").is_string()) {
    s.start_time = doc.at("start_time").get<std::string>();
  }
  s.meta = doc.value("meta", json());
  s.merged_from = doc.value("merged_from", json());
  s.run = doc.value("run", json());
  return s;
}

std::string SweepIndex::SweepName() const {
  if (sweep.is_object() && sweep.contains("name") && sweep.at("name").is_string()) {
    return sweep.at("name").get<std::string>();
  }
  std::string name;
  if (!merged_from.is_array()) return name;
  std::set<std::string> names;
  for (const json& m : merged_from) {
    if (m.is_object() && m.contains("sweep") && m.at("sweep").is_object()) {
      names.insert(m.at("sweep").value("name", std::string()));
    } else if (m.is_object() && m.contains("name") && m.at("name").is_string()) {
      names.insert(m.at("name").get<std::string>());
    }
  }
  for (const std::string& n : names) name += (name.empty() ? "" : "+") + n;
  return name;
}

}  // namespace adb::results
