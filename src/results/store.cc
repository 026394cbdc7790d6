#include "results/store.h"

#include <sqlite3.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <set>
#include <utility>

#include "common/config_error.h"
#include "results/series_file.h"
#include "results/sqlite.h"

namespace adb::results {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS store_info(key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS cells(
  id TEXT PRIMARY KEY,
  robot TEXT NOT NULL, method TEXT NOT NULL, method_label TEXT NOT NULL,
  load TEXT NOT NULL, noise TEXT NOT NULL, seed INTEGER NOT NULL,
  status TEXT NOT NULL, error TEXT,
  config_hash TEXT NOT NULL, method_params TEXT, schema_version INTEGER NOT NULL,
  cell_file TEXT NOT NULL, series_file TEXT, series_bytes INTEGER, series_crc32 TEXT,
  start_time TEXT, duration_s REAL, cpu_s REAL);
CREATE INDEX IF NOT EXISTS cells_group ON cells(robot, method, load, noise);
CREATE TABLE IF NOT EXISTS metrics(
  cell_id TEXT NOT NULL, metric TEXT NOT NULL, value REAL,
  PRIMARY KEY(cell_id, metric)) WITHOUT ROWID;
CREATE TABLE IF NOT EXISTS iteration_metrics(
  cell_id TEXT NOT NULL, iteration INTEGER NOT NULL, metric TEXT NOT NULL, joint INTEGER,
  value REAL);
CREATE INDEX IF NOT EXISTS iteration_metrics_cell ON iteration_metrics(cell_id);
CREATE TABLE IF NOT EXISTS segment_metrics(
  cell_id TEXT NOT NULL, segment INTEGER NOT NULL, metric TEXT NOT NULL, value REAL, text TEXT);
CREATE INDEX IF NOT EXISTS segment_metrics_cell ON segment_metrics(cell_id);
)sql";

constexpr const char* kCellColumns =
    "id, robot, method, method_label, load, noise, seed, status, error, config_hash, "
    "method_params, schema_version, cell_file, series_file, series_bytes, series_crc32, "
    "start_time, duration_s, cpu_s";

// the per-cell tables, each with a cell_id column
constexpr const char* kDeletes[] = {
    "DELETE FROM metrics WHERE cell_id = ?1", "DELETE FROM iteration_metrics WHERE cell_id = ?1",
    "DELETE FROM segment_metrics WHERE cell_id = ?1", "DELETE FROM cells WHERE id = ?1"};

std::optional<double> Number(const json& v) {
  if (v.is_boolean()) return v.get<bool>() ? 1.0 : 0.0;
  if (v.is_number()) return v.get<double>();
  return std::nullopt;
}

std::optional<double> OptionalNumber(const json& obj, const char* key) {
  if (!obj.is_object() || !obj.contains(key)) return std::nullopt;
  return Number(obj.at(key));
}

void BindOptionalText(Statement& s, int i, const std::optional<std::string>& v) {
  if (v) {
    s.Bind(i, *v);
  } else {
    s.BindNull(i);
  }
}

StoredCell ReadCellRow(const Statement& s) {
  StoredCell c;
  c.id = s.Text(0);
  c.labels = {s.Text(1), s.Text(2), s.Text(4), s.Text(5)};
  c.method_label = s.Text(3);
  c.seed = static_cast<std::uint64_t>(s.Int(6));
  c.status = s.Text(7);
  if (!s.IsNull(8)) c.error = s.Text(8);
  c.config_hash = s.Text(9);
  c.cell_file = s.Text(12);
  if (!s.IsNull(13)) {
    c.series_file = SeriesFileRef{s.Text(13), static_cast<std::uint64_t>(s.Int(14)), s.Text(15)};
  }
  c.start_time = s.Text(16);
  c.duration_s = s.OptionalReal(17);
  c.cpu_s = s.OptionalReal(18);
  return c;
}

// the cell files (<id>.json, not hidden) of cells/, sorted
std::vector<fs::path> CellJsonFiles(const fs::path& cells_dir) {
  std::vector<fs::path> out;
  for (const fs::directory_entry& e : fs::directory_iterator(cells_dir)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && e.path().extension() == ".json" && name[0] != '.') {
      out.push_back(e.path());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

// the file's cell when it is valid (its id its name, its series file intact), else why not
std::optional<CellDocument> ReadValidCell(const fs::path& file, std::string* why) {
  try {
    CellDocument doc = ReadCellFile(file);
    if (doc.id != file.stem().string()) {
      throw ConfigError(file.string(), "/id", "\"" + doc.id + "\" does not match the file name");
    }
    CheckSeriesFile(file, doc);
    return doc;
  } catch (const ConfigError& e) {
    if (e.path() == "/schema_version") throw;
    *why = e.what();
    return std::nullopt;
  }
}

bool RowMatches(const StoredCell& row, const CellDocument& doc) {
  const json start = doc.meta.is_object() ? doc.meta.value("start_time", json()) : json();
  return row.status == doc.status && row.series_file == doc.series_file &&
         row.labels == doc.labels && row.seed == doc.seed &&
         row.start_time == (start.is_string() ? start.get<std::string>() : std::string());
}

}  // namespace

std::string ConfigHashWithoutSeed(const json& config) {
  json c = config;
  if (c.is_object()) c.erase("seed");
  const std::string text = c.dump();
  std::uint64_t h = 14695981039346656037ull;
  for (const unsigned char ch : text) {
    h ^= ch;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

fs::path ResultStore::PathIn(const fs::path& dir) { return dir / kStoreFileName; }

ResultStore::ResultStore(const fs::path& dir)
    : dir_(dir), db_(std::make_unique<Database>(PathIn(dir).string())) {
  db_->Exec("PRAGMA journal_mode=WAL");
  db_->Exec("PRAGMA synchronous=FULL");
  db_->Exec(kSchema);
  Statement version(*db_, "SELECT value FROM store_info WHERE key = 'store_version'");
  if (version.Step()) {
    if (version.Text(0) != std::to_string(kStoreVersion)) {
      throw SqliteError(PathIn(dir).string() + ": store version " + version.Text(0) +
                        " is not supported (this adaptbench writes version " +
                        std::to_string(kStoreVersion) + "; adaptbench index rebuilds it)");
    }
  } else {
    Statement put(*db_, "INSERT INTO store_info(key, value) VALUES ('store_version', ?1)");
    put.Bind(1, std::to_string(kStoreVersion)).Run();
  }
}

ResultStore::~ResultStore() = default;

void ResultStore::PutRows(const CellDocument& doc) {
  for (const char* sql : kDeletes) Statement(*db_, sql).Bind(1, doc.id).Run();
  Statement cell(*db_,
                 "INSERT INTO cells(id, robot, method, method_label, load, noise, seed, status, "
                 "error, config_hash, method_params, schema_version, cell_file, series_file, "
                 "series_bytes, series_crc32, start_time, duration_s, cpu_s) VALUES (?1, ?2, ?3, "
                 "?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18, ?19)");
  const json& method = doc.config.contains("method") ? doc.config.at("method") : json();
  const std::string label = method.is_object() && method.value("label", json()).is_string()
                                ? method.at("label").get<std::string>()
                                : doc.labels.method;
  cell.Bind(1, doc.id)
      .Bind(2, doc.labels.robot)
      .Bind(3, doc.labels.method)
      .Bind(4, label)
      .Bind(5, doc.labels.load)
      .Bind(6, doc.labels.noise)
      .Bind(7, static_cast<std::int64_t>(doc.seed))
      .Bind(8, doc.status);
  BindOptionalText(cell, 9, doc.error);
  cell.Bind(10, ConfigHashWithoutSeed(doc.config));
  if (method.is_object() && method.contains("params")) {
    cell.Bind(11, method.at("params").dump());
  } else {
    cell.BindNull(11);
  }
  cell.Bind(12, static_cast<std::int64_t>(doc.schema_version)).Bind(13, doc.id + ".json");
  if (doc.series_file) {
    cell.Bind(14, doc.series_file->name)
        .Bind(15, static_cast<std::int64_t>(doc.series_file->bytes))
        .Bind(16, doc.series_file->crc32);
  } else {
    cell.BindNull(14).BindNull(15).BindNull(16);
  }
  const json start = doc.meta.is_object() ? doc.meta.value("start_time", json()) : json();
  if (start.is_string()) {
    cell.Bind(17, start.get<std::string>());
  } else {
    cell.BindNull(17);
  }
  cell.Bind(18, OptionalNumber(doc.meta, "duration_s"))
      .Bind(19, OptionalNumber(doc.timing, "cpu_s"))
      .Run();

  const json& m = doc.metrics;
  if (m.contains("summary") && m.at("summary").is_object()) {
    Statement put(*db_, "INSERT INTO metrics(cell_id, metric, value) VALUES (?1, ?2, ?3)");
    for (const auto& [name, v] : m.at("summary").items()) {
      put.Bind(1, doc.id).Bind(2, name).Bind(3, Number(v)).Run();
    }
  }
  if (m.contains("per_iteration") && m.at("per_iteration").is_array()) {
    Statement put(*db_,
                  "INSERT INTO iteration_metrics(cell_id, iteration, metric, joint, value) "
                  "VALUES (?1, ?2, ?3, ?4, ?5)");
    const json& its = m.at("per_iteration");
    for (std::size_t k = 0; k < its.size(); ++k) {
      if (!its[k].is_object()) continue;
      const auto iteration = static_cast<std::int64_t>(
          its[k].value("iteration", json(k)).is_number() ? its[k].at("iteration").get<double>()
                                                         : static_cast<double>(k));
      for (const auto& [name, v] : its[k].items()) {
        if (name == "iteration") continue;
        if (v.is_array()) {
          for (std::size_t j = 0; j < v.size(); ++j) {
            put.Bind(1, doc.id)
                .Bind(2, iteration)
                .Bind(3, name)
                .Bind(4, static_cast<std::int64_t>(j))
                .Bind(5, Number(v[j]))
                .Run();
          }
        } else if (v.is_number() || v.is_boolean() || v.is_null()) {
          put.Bind(1, doc.id).Bind(2, iteration).Bind(3, name).BindNull(4).Bind(5, Number(v)).Run();
        }
      }
    }
  }
  if (m.contains("segments") && m.at("segments").is_array()) {
    Statement put(*db_,
                  "INSERT INTO segment_metrics(cell_id, segment, metric, value, text) "
                  "VALUES (?1, ?2, ?3, ?4, ?5)");
    const json& segs = m.at("segments");
    for (std::size_t k = 0; k < segs.size(); ++k) {
      if (!segs[k].is_object()) continue;
      const auto add = [&](const std::string& name, const json& v) {
        put.Bind(1, doc.id).Bind(2, static_cast<std::int64_t>(k)).Bind(3, name).Bind(4, Number(v));
        if (v.is_string()) {
          put.Bind(5, v.get<std::string>());
        } else {
          put.BindNull(5);
        }
        put.Run();
      };
      for (const auto& [name, v] : segs[k].items()) {
        if (v.is_object()) {
          for (const auto& [key, w] : v.items()) {
            if (!w.is_structured()) add(name + "." + key, w);
          }
        } else if (!v.is_array()) {
          add(name, v);
        }
      }
    }
  }
}

void ResultStore::Put(const CellDocument& doc) {
  Transaction t(*db_);
  PutRows(doc);
  t.Commit();
}

void ResultStore::PutAll(const std::vector<const CellDocument*>& docs) {
  Transaction t(*db_);
  for (const CellDocument* doc : docs) PutRows(*doc);
  t.Commit();
}

void ResultStore::Remove(const std::string& id) {
  Transaction t(*db_);
  for (const char* sql : kDeletes) Statement(*db_, sql).Bind(1, id).Run();
  t.Commit();
}

std::vector<std::string> ResultStore::Ids() {
  std::vector<std::string> ids;
  Statement s(*db_, "SELECT id FROM cells ORDER BY id");
  while (s.Step()) ids.push_back(s.Text(0));
  return ids;
}

std::vector<StoredCell> ResultStore::Cells() {
  std::vector<StoredCell> out;
  Statement s(*db_, (std::string("SELECT ") + kCellColumns + " FROM cells ORDER BY id").c_str());
  while (s.Step()) out.push_back(ReadCellRow(s));
  return out;
}

std::optional<StoredCell> ResultStore::Cell(const std::string& id) {
  Statement s(*db_, (std::string("SELECT ") + kCellColumns + " FROM cells WHERE id = ?1").c_str());
  s.Bind(1, id);
  if (!s.Step()) return std::nullopt;
  return ReadCellRow(s);
}

void ResultStore::ForEachMetric(const std::function<void(const StoredMetric&)>& f) {
  Statement s(*db_, "SELECT cell_id, metric, value FROM metrics ORDER BY cell_id, metric");
  while (s.Step()) f({s.Text(0), s.Text(1), s.OptionalReal(2)});
}

std::vector<StoredMetric> ResultStore::Metrics(const std::string& id) {
  std::vector<StoredMetric> out;
  Statement s(*db_,
              "SELECT cell_id, metric, value FROM metrics WHERE cell_id = ?1 ORDER BY metric");
  s.Bind(1, id);
  while (s.Step()) out.push_back({s.Text(0), s.Text(1), s.OptionalReal(2)});
  return out;
}

void RemoveStore(const fs::path& dir) {
  std::error_code ec;
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) {
    fs::remove(dir / (std::string(kStoreFileName) + suffix), ec);
  }
}

StoreRepair RepairStore(const fs::path& dir) {
  const fs::path cells_dir = dir / "cells";
  std::error_code ec;
  if (!fs::is_directory(cells_dir, ec)) {
    throw ConfigError(cells_dir.string(), "", "missing: the result directory has no cells/");
  }
  ResultStore store(dir);
  std::map<std::string, StoredCell> rows;
  for (StoredCell& c : store.Cells()) rows.emplace(c.id, std::move(c));
  StoreRepair r;
  std::set<std::string> valid;
  std::vector<CellDocument> to_put;
  for (const fs::path& file : CellJsonFiles(cells_dir)) {
    std::string why;
    std::optional<CellDocument> doc = ReadValidCell(file, &why);
    if (!doc) {
      r.invalid.push_back({file.string(), why});
      continue;
    }
    valid.insert(doc->id);
    const auto row = rows.find(doc->id);
    if (row != rows.end() && RowMatches(row->second, *doc)) {
      ++r.kept;
      continue;
    }
    to_put.push_back(std::move(*doc));
    // the cells are put in batches, so that memory holds no more than a batch of documents
    if (to_put.size() >= 256) {
      std::vector<const CellDocument*> batch;
      for (const CellDocument& d : to_put) batch.push_back(&d);
      store.PutAll(batch);
      r.added += static_cast<int>(to_put.size());
      to_put.clear();
    }
  }
  std::vector<const CellDocument*> batch;
  for (const CellDocument& d : to_put) batch.push_back(&d);
  store.PutAll(batch);
  r.added += static_cast<int>(to_put.size());
  for (const auto& [id, row] : rows) {
    if (valid.count(id) == 0) {
      store.Remove(id);
      ++r.removed;
    }
  }
  return r;
}

StoreRepair RebuildStore(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir / "cells", ec)) {
    throw ConfigError((dir / "cells").string(), "",
                      "missing: not a result directory of 'adaptbench run' or 'adaptbench merge'");
  }
  RemoveStore(dir);
  return RepairStore(dir);
}

void MergeStores(const fs::path& out_dir, const std::vector<StoreSource>& sources) {
  RemoveStore(out_dir);
  ResultStore out(out_dir);
  Database& db = out.db();
  for (const StoreSource& source : sources) {
    std::error_code ec;
    const fs::path in = ResultStore::PathIn(source.dir);
    std::vector<const CellDocument*> from_docs;
    if (source.dir.empty() || !fs::is_regular_file(in, ec)) {
      from_docs = source.cells;
    } else {
      // the input's own rows, copied table by table
      Statement attach(db, "ATTACH DATABASE ?1 AS source");
      attach.Bind(1, in.string()).Run();
      try {
        Transaction t(db);
        Statement cell(db, (std::string("INSERT INTO main.cells(") + kCellColumns + ") SELECT " +
                            kCellColumns + " FROM source.cells WHERE id = ?1")
                               .c_str());
        Statement metrics(db,
                          "INSERT INTO main.metrics(cell_id, metric, value) SELECT cell_id, "
                          "metric, value FROM source.metrics WHERE cell_id = ?1");
        Statement iterations(db,
                             "INSERT INTO main.iteration_metrics(cell_id, iteration, metric, "
                             "joint, value) SELECT cell_id, iteration, metric, joint, value FROM "
                             "source.iteration_metrics WHERE cell_id = ?1");
        Statement segments(db,
                           "INSERT INTO main.segment_metrics(cell_id, segment, metric, value, "
                           "text) SELECT cell_id, segment, metric, value, text FROM "
                           "source.segment_metrics WHERE cell_id = ?1");
        for (const CellDocument* doc : source.cells) {
          for (const char* sql : kDeletes) Statement(db, sql).Bind(1, doc->id).Run();
          cell.Bind(1, doc->id).Run();
          const bool copied = sqlite3_changes(db.handle()) == 1;
          const std::optional<StoredCell> row = copied ? out.Cell(doc->id) : std::nullopt;
          if (!row || !RowMatches(*row, *doc)) {
            from_docs.push_back(doc);  // a row the input's store lacks: made from the document
            continue;
          }
          for (Statement* s : {&metrics, &iterations, &segments}) s->Bind(1, doc->id).Run();
        }
        t.Commit();
      } catch (...) {
        db.Exec("DETACH DATABASE source");
        throw;
      }
      db.Exec("DETACH DATABASE source");
    }
    if (!from_docs.empty()) out.PutAll(from_docs);
  }
}

}  // namespace adb::results
