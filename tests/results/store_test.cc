// Tests for results/store.h: the result store in SQLite (append, rebuild, repair after a crash,
// merge of two stores).

#include "results/store.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <string>

#include "common/config_error.h"
#include "common/json_io.h"
#include "results/series_file.h"
#include "results/sqlite.h"

namespace adb::results {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

CellDocument Cell(const std::string& id, std::uint64_t seed, const std::string& status = "ok") {
  CellDocument d;
  d.id = id;
  d.labels = {"arm3", "lwpr", "sudden", "0"};
  d.seed = seed;
  d.config = {{"robot", json::object()},
              {"method", {{"name", "lwpr"}, {"label", "lwpr[a=1]"}, {"params", {{"a", 1}}}}},
              {"load", json::object()},
              {"noise", json::object()},
              {"episode", json::object()},
              {"seed", seed}};
  d.status = status;
  if (status != "ok") d.error = "why";
  // a value whose bits a decimal print would not keep at 15 digits
  d.metrics = {
      {"summary", {{"nmse", 0.1 * static_cast<double>(seed) + 1e-17}, {"gone", nullptr}}},
      {"per_iteration", {{{"iteration", 0}, {"nmse", {0.5, 0.25}}, {"task_space_error", 0.125}}}},
      {"segments",
       {{{"start", 0.0}, {"payload", "none"}, {"censored", nullptr}},
        {{"start", 48.0},
         {"adaptation_time", 1.5},
         {"censored", false},
         {"before", {{"settled_error", 0.01}}}}}}};
  d.series = {{"t", {0.0, 0.5}}, {"e", {static_cast<double>(seed), 1.0}}};
  d.timing = {{"cpu_s", 2.5}};
  d.meta = {{"adaptbench_version", "0.1.0"},
            {"compiler", "GNU"},
            {"cxx_flags", ""},
            {"build_type", "Release"},
            {"start_time", "2026-01-01T00:00:0" + std::to_string(seed) + ".000Z"},
            {"git", {{"commit", nullptr}}},
            {"host", nullptr},
            {"duration_s", 3.0}};
  return d;
}

class StoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("adb_store_test_" +
             std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(root_);
    for (const char* d : {"a", "b", "out"}) fs::create_directories(root_ / d / "cells");
  }
  void TearDown() override { fs::remove_all(root_); }
  // writes the cell's files as run does, and (when `row`) its row
  CellDocument Write(const fs::path& dir, CellDocument d, bool row = true) {
    WriteCellFiles(dir / "cells", &d);
    if (row) ResultStore(dir).Put(d);
    return d;
  }
  static std::map<std::string, std::optional<double>> SummaryOf(ResultStore& s,
                                                                const std::string& id) {
    std::map<std::string, std::optional<double>> out;
    for (const StoredMetric& m : s.Metrics(id)) out[m.metric] = m.value;
    return out;
  }
  fs::path root_;
};

TEST_F(StoreTest, PutWritesTheCellsIdentityAndItsScalarsBitForBit) {
  const CellDocument d = Write(root_ / "a", Cell("000000000000000a", 1));
  ResultStore s(root_ / "a");
  ASSERT_EQ(s.Ids(), std::vector<std::string>{"000000000000000a"});
  const std::optional<StoredCell> c = s.Cell("000000000000000a");
  ASSERT_TRUE(c);
  EXPECT_EQ(c->labels, d.labels);
  EXPECT_EQ(c->method_label, "lwpr[a=1]");
  EXPECT_EQ(c->seed, 1u);
  EXPECT_EQ(c->status, "ok");
  EXPECT_FALSE(c->error);
  EXPECT_EQ(c->config_hash, ConfigHashWithoutSeed(d.config));
  EXPECT_EQ(c->series_file, d.series_file);
  EXPECT_EQ(c->cpu_s, 2.5);
  const auto summary = SummaryOf(s, "000000000000000a");
  ASSERT_EQ(summary.size(), 2u);
  EXPECT_EQ(summary.at("nmse"), d.metrics["summary"]["nmse"].get<double>());  // exact
  EXPECT_FALSE(summary.at("gone"));
  // a second seed of the same configuration has the same config hash
  Write(root_ / "a", Cell("000000000000000b", 2, "failed"));
  EXPECT_EQ(s.Cell("000000000000000b")->config_hash, c->config_hash);
  EXPECT_EQ(s.Cell("000000000000000b")->error, "why");
  // per-iteration and segment scalars, queryable as rows
  Statement it(s.db(),
               "SELECT joint, value FROM iteration_metrics WHERE cell_id = ?1 AND metric = "
               "'nmse' ORDER BY joint");
  it.Bind(1, std::string("000000000000000a"));
  ASSERT_TRUE(it.Step());
  EXPECT_EQ(it.Int(0), 0);
  EXPECT_EQ(it.Real(1), 0.5);
  ASSERT_TRUE(it.Step());
  EXPECT_EQ(it.Real(1), 0.25);
  EXPECT_FALSE(it.Step());
  Statement seg(s.db(),
                "SELECT segment, metric, value, text FROM segment_metrics WHERE cell_id = ?1 "
                "ORDER BY segment, metric");
  seg.Bind(1, std::string("000000000000000a"));
  std::vector<std::string> rows;
  while (seg.Step()) {
    rows.push_back(std::to_string(seg.Int(0)) + " " + seg.Text(1) + " " +
                   (seg.IsNull(2) ? "null" : std::to_string(seg.Real(2))) + " " + seg.Text(3));
  }
  EXPECT_EQ(rows, (std::vector<std::string>{"0 censored null ", "0 payload null none",
                                            "0 start 0.000000 ", "1 adaptation_time 1.500000 ",
                                            "1 before.settled_error 0.010000 ",
                                            "1 censored 0.000000 ", "1 start 48.000000 "}));
  // put again: replaced, not doubled
  s.Put(d);
  Statement count(s.db(), "SELECT count(*) FROM metrics");
  ASSERT_TRUE(count.Step());
  EXPECT_EQ(count.Int(0), 4);
}

TEST_F(StoreTest, RebuildFromCellsEqualsTheStoreTheRunWrote) {
  for (int i = 1; i <= 3; ++i) Write(root_ / "a", Cell("00000000000000a" + std::to_string(i), i));
  ResultStore before(root_ / "a");
  const std::vector<StoredCell> rows = before.Cells();
  std::vector<StoredMetric> metrics;
  before.ForEachMetric([&](const StoredMetric& m) { metrics.push_back(m); });
  const StoreRepair r = RebuildStore(root_ / "a");
  EXPECT_EQ(r.added, 3);
  EXPECT_EQ(r.removed, 0);
  ResultStore after(root_ / "a");
  const std::vector<StoredCell> rebuilt = after.Cells();
  ASSERT_EQ(rebuilt.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rebuilt[i].id, rows[i].id);
    EXPECT_EQ(rebuilt[i].series_file, rows[i].series_file);
    EXPECT_EQ(rebuilt[i].start_time, rows[i].start_time);
  }
  std::vector<StoredMetric> again;
  after.ForEachMetric([&](const StoredMetric& m) { again.push_back(m); });
  ASSERT_EQ(again.size(), metrics.size());
  for (std::size_t i = 0; i < again.size(); ++i) EXPECT_EQ(again[i].value, metrics[i].value);
}

TEST_F(StoreTest, RepairAfterACrashRemovesRowsWithoutAValidFileAndAddsMissingRows) {
  Write(root_ / "a", Cell("00000000000000a1", 1));
  // killed after the cell's files, before its row
  Write(root_ / "a", Cell("00000000000000a2", 2), /*row=*/false);
  // a row whose cell file is gone, and one whose series file is truncated
  const CellDocument lost = Write(root_ / "a", Cell("00000000000000a3", 3));
  fs::remove(root_ / "a" / "cells" / "00000000000000a3.json");
  const CellDocument torn = Write(root_ / "a", Cell("00000000000000a4", 4));
  const fs::path series = root_ / "a" / "cells" / torn.series_file->name;
  WriteFileAtomic(series, ReadTextFile(series).substr(0, 30));
  // a rerun's cell file whose row is the earlier run's (killed before the new row)
  CellDocument rerun = Cell("00000000000000a5", 5, "failed");
  Write(root_ / "a", rerun);
  rerun = Cell("00000000000000a5", 5);
  rerun.meta["start_time"] = "2026-02-02T00:00:00.000Z";
  Write(root_ / "a", rerun, /*row=*/false);

  const StoreRepair r = RepairStore(root_ / "a");
  EXPECT_EQ(r.added, 2);    // a2, a5
  EXPECT_EQ(r.removed, 2);  // a3, a4
  EXPECT_EQ(r.kept, 1);     // a1
  ASSERT_EQ(r.invalid.size(), 1u);
  EXPECT_NE(r.invalid[0].error.find(series.string()), std::string::npos) << r.invalid[0].error;
  ResultStore s(root_ / "a");
  EXPECT_EQ(s.Ids(),
            (std::vector<std::string>{"00000000000000a1", "00000000000000a2", "00000000000000a5"}));
  EXPECT_EQ(s.Cell("00000000000000a5")->status, "ok");
  EXPECT_TRUE(SummaryOf(s, "00000000000000a3").empty());
  // a second repair changes nothing
  const StoreRepair again = RepairStore(root_ / "a");
  EXPECT_EQ(again.added + again.removed, 0);
  EXPECT_EQ(again.kept, 3);
}

TEST_F(StoreTest, MergeCopiesTheRowsOfBothStoresWithoutReadingCellFiles) {
  std::vector<CellDocument> a, b;
  a.push_back(Write(root_ / "a", Cell("00000000000000a1", 1)));
  a.push_back(Write(root_ / "a", Cell("00000000000000a2", 2)));
  b.push_back(Write(root_ / "b", Cell("00000000000000b1", 3)));
  // the cell files are gone: the rows can only come from the stores
  fs::remove_all(root_ / "a" / "cells");
  fs::remove_all(root_ / "b" / "cells");
  MergeStores(root_ / "out", {{root_ / "a", {&a[0], &a[1]}}, {root_ / "b", {&b[0]}}});
  ResultStore out(root_ / "out");
  EXPECT_EQ(out.Ids(),
            (std::vector<std::string>{"00000000000000a1", "00000000000000a2", "00000000000000b1"}));
  EXPECT_EQ(SummaryOf(out, "00000000000000b1").at("nmse"),
            b[0].metrics["summary"]["nmse"].get<double>());
  Statement it(out.db(), "SELECT count(*) FROM iteration_metrics");
  ASSERT_TRUE(it.Step());
  EXPECT_EQ(it.Int(0), 3 * 3);
  // only the cells given are taken; a source without a store gives rows from its documents
  fs::remove_all(root_ / "b");
  fs::create_directories(root_ / "b");
  MergeStores(root_ / "out", {{root_ / "a", {&a[1]}}, {root_ / "b", {&b[0]}}});
  ResultStore again(root_ / "out");
  EXPECT_EQ(again.Ids(), (std::vector<std::string>{"00000000000000a2", "00000000000000b1"}));
  EXPECT_EQ(again.Cell("00000000000000b1")->series_file, b[0].series_file);
}

TEST_F(StoreTest, ValuesAreBoundNeverSplicedIntoSql) {
  CellDocument d = Cell("00000000000000a1", 1);
  d.labels.method = "x'); DROP TABLE cells; --";
  d.metrics["summary"]["a'b"] = 1.0;
  Write(root_ / "a", d);
  ResultStore s(root_ / "a");
  EXPECT_EQ(s.Cell("00000000000000a1")->labels.method, d.labels.method);
  EXPECT_EQ(SummaryOf(s, "00000000000000a1").at("a'b"), 1.0);
}

}  // namespace
}  // namespace adb::results
