// Tests for results/result_dir.h: reading a result directory.

#include "results/result_dir.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "common/config_error.h"
#include "common/json_io.h"

namespace adb::results {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// a valid cell document
CellDocument Cell(const std::string& id, std::uint64_t seed, const std::string& status = "ok") {
  CellDocument d;
  d.id = id;
  d.labels = {"arm3", "pd", "a", "0"};
  d.seed = seed;
  d.config = {{"robot", json::object()}, {"method", json::object()},  {"load", json::object()},
              {"noise", json::object()}, {"episode", json::object()}, {"seed", seed}};
  d.status = status;
  if (status != "ok") d.error = "why";
  d.metrics = {{"summary", {{"nmse", 0.1 * static_cast<double>(seed)}}}};
  d.meta = {{"adaptbench_version", "0.1.0"},
            {"compiler", "GNU"},
            {"cxx_flags", ""},
            {"build_type", "Release"},
            {"start_time", "2026-01-01T00:00:00.000Z"},
            {"git", {{"commit", nullptr}}},
            {"host", nullptr},
            {"duration_s", 0.0}};
  return d;
}

class ResultDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("adb_result_dir_test_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "cells");
    // three cells; sweep.json lists them in the order c, a, b
    for (const auto& [id, seed] :
         {std::pair{"000000000000000a", 1}, {"000000000000000b", 2}, {"000000000000000c", 3}}) {
      WriteCell(Cell(id, seed));
    }
    SweepIndex index;
    index.grid = json::array();
    index.cells = {"000000000000000c", "000000000000000a", "000000000000000b"};
    for (const std::string& id : index.cells) index.grid.push_back({{"id", id}});
    index.sweep = {{"name", "tiny"}};
    WriteFileAtomic(dir_ / "sweep.json", index.ToJson().dump(1));
    WriteSummary();
  }
  // summary.json as a run writes it: what the cells give
  void WriteSummary() {
    ReadOptions o;
    o.require_summary = false;
    o.verify_summary = false;
    ResultDir r = ReadResultDir(dir_, o);
    WriteFileAtomic(dir_ / "summary.json", DeriveSummary(r, nullptr, nullptr).ToJson().dump(1));
  }
  // sweep.json lists `ids` as well
  void List(const std::vector<std::string>& ids) {
    SweepIndex index = SweepIndex::FromJson(ReadJsonFile(dir_ / "sweep.json"), "sweep.json");
    for (const std::string& id : ids) {
      index.cells.push_back(id);
      index.grid.push_back({{"id", id}});
    }
    WriteFileAtomic(dir_ / "sweep.json", index.ToJson().dump(1));
  }
  void TearDown() override { fs::remove_all(dir_); }
  void WriteCell(const CellDocument& d) {
    WriteFileAtomic(dir_ / "cells" / (d.id + ".json"), d.ToJson().dump(1));
  }
  std::string ErrorOf(const ReadOptions& o = {}) {
    try {
      ReadResultDir(dir_, o);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "no error";
  }
  fs::path dir_;
};

TEST_F(ResultDirTest, ReadsEveryDocumentInSweepOrder) {
  const ResultDir r = ReadResultDir(dir_);
  ASSERT_EQ(r.cells.size(), 3u);
  EXPECT_EQ(r.cells[0].doc.id, "000000000000000c");
  EXPECT_EQ(r.cells[1].doc.id, "000000000000000a");
  EXPECT_EQ(r.cells[2].doc.seed, 2u);
  EXPECT_EQ(r.cells[0].file, dir_ / "cells" / "000000000000000c.json");
  EXPECT_TRUE(r.summary.has_value());
  ASSERT_TRUE(r.index.has_value());
  EXPECT_EQ(r.sweep_name, "tiny");
  EXPECT_TRUE(r.unreadable.empty());
}

TEST_F(ResultDirTest, InvalidAndMissingCellsAreErrorsOrListed) {
  json bad = Cell("000000000000000a", 1).ToJson();
  bad["status"] = 3;
  WriteFileAtomic(dir_ / "cells" / "000000000000000a.json", bad.dump());
  fs::remove(dir_ / "cells" / "000000000000000b.json");
  const std::string file_a = (dir_ / "cells" / "000000000000000a.json").string();
  ReadOptions o;
  o.invalid_hint = "; try harder";
  EXPECT_EQ(ErrorOf(o), file_a +
                            ": /status: must be one of \"ok\", \"diverged\", \"failed\", "
                            "got 3; try harder");
  o.allow_invalid = true;
  const ResultDir r = ReadResultDir(dir_, o);
  ASSERT_EQ(r.cells.size(), 1u);
  ASSERT_EQ(r.unreadable.size(), 2u);
  EXPECT_EQ(r.unreadable[0].file, file_a);
  EXPECT_EQ(r.unreadable[0].error.rfind("/status: must be one of", 0), 0u) << r.unreadable[0].error;
  EXPECT_EQ(r.unreadable[1].error, "missing: listed in sweep.json, no file (not run or lost)");

  WriteCell(Cell("000000000000000a", 1));
  EXPECT_EQ(ErrorOf(), (dir_ / "cells" / "000000000000000b.json").string() +
                           ": missing: sweep.json lists this cell but it has no file (an "
                           "unfinished run? run it again with --resume)");
}

TEST_F(ResultDirTest, AnotherSchemaVersionIsRefusedEvenWhenInvalidCellsAreAllowed) {
  json doc = Cell("000000000000000b", 2).ToJson();
  doc["schema_version"] = 99;
  WriteFileAtomic(dir_ / "cells" / "000000000000000b.json", doc.dump());
  ReadOptions o;
  o.allow_invalid = true;
  EXPECT_EQ(ErrorOf(o), (dir_ / "cells" / "000000000000000b.json").string() +
                            ": /schema_version: 99 is not supported (this adaptbench reads "
                            "version 3)");
  WriteCell(Cell("000000000000000b", 2));
  WriteFileAtomic(dir_ / "summary.json",
                  json{{"schema_version", 99}, {"groups", json::array()}}.dump());
  EXPECT_EQ(ErrorOf(), (dir_ / "summary.json").string() +
                           ": /schema_version: 99 is not supported (this adaptbench reads "
                           "version 3)");
}

TEST_F(ResultDirTest, DuplicateLabelsAndSeedOrAForeignIdAreRefused) {
  List({"000000000000000d", "000000000000000e"});
  CellDocument twin = Cell("000000000000000d", 1);
  WriteCell(twin);
  EXPECT_NE(ErrorOf().find("000000000000000d.json: /seed: has the labels and seed 1 of "),
            std::string::npos)
      << ErrorOf();
  fs::remove(dir_ / "cells" / "000000000000000d.json");
  WriteFileAtomic(dir_ / "cells" / "000000000000000e.json",
                  Cell("000000000000000f", 7).ToJson().dump());
  EXPECT_NE(ErrorOf().find("000000000000000e.json: /id: \"000000000000000f\" does not match"),
            std::string::npos)
      << ErrorOf();
}

TEST_F(ResultDirTest, ListedOnlyAndMissingFiles) {
  WriteCell(Cell("000000000000000d", 4));  // not listed in sweep.json
  ReadOptions o;
  o.listed_only = true;
  EXPECT_EQ(ReadResultDir(dir_, o).cells.size(), 3u);
  // a file sweep.json does not list is foreign, read by no reader
  EXPECT_EQ(ReadResultDir(dir_).cells.size(), 3u);
  EXPECT_EQ(ReadResultDir(dir_).foreign.size(), 1u);
  fs::remove(dir_ / "summary.json");
  o.require_summary = false;
  EXPECT_FALSE(ReadResultDir(dir_, o).summary.has_value());
  EXPECT_NE(ErrorOf().find("summary.json: missing"), std::string::npos) << ErrorOf();
  fs::remove_all(dir_ / "cells");
  EXPECT_NE(ErrorOf(o).find("cells: missing"), std::string::npos) << ErrorOf(o);
  fs::remove_all(dir_);
  EXPECT_NE(ErrorOf().find("no such result directory"), std::string::npos) << ErrorOf();
}

TEST_F(ResultDirTest, ForeignFilesAreNamedAndSkippedByEveryReadingMode) {
  WriteFileAtomic(dir_ / "cells" / "extra.json", "{\"not\": \"a cell\"}");
  WriteFileAtomic(dir_ / "cells" / "notes.txt", "mine");
  WriteCell(Cell("000000000000000d", 1));  // a copied cell: same labels and seed as a
  for (const bool listed_only : {false, true}) {
    for (const bool allow_invalid : {false, true}) {
      ReadOptions o;
      o.listed_only = listed_only;
      o.allow_invalid = allow_invalid;
      const ResultDir r = ReadResultDir(dir_, o);
      EXPECT_EQ(r.cells.size(), 3u);
      EXPECT_TRUE(r.unreadable.empty());
      ASSERT_EQ(r.foreign.size(), 3u);
      EXPECT_EQ(r.foreign[0], dir_ / "cells" / "000000000000000d.json");
      EXPECT_EQ(r.foreign[1], dir_ / "cells" / "extra.json");
      EXPECT_EQ(r.foreign[2], dir_ / "cells" / "notes.txt");
    }
  }
}

TEST_F(ResultDirTest, ASummaryThatDisagreesWithTheCellsIsRefusedOrListed) {
  const fs::path file = dir_ / "summary.json";
  const json good = ReadJsonFile(file);
  EXPECT_EQ(ErrorOf(), "no error");
  json edited = good;
  edited["groups"][0]["metrics"]["nmse"]["mean"] = 0.5;
  WriteFileAtomic(file, edited.dump());
  const std::string error = ErrorOf();
  EXPECT_EQ(error.rfind(file.string() +
                            ": /groups/arm3 pd a 0/metrics/nmse/mean: disagrees with the cells: "
                            "is 0.5, the cells give 0.2",
                        0),
            0u)
      << error;
  ReadOptions o;
  o.allow_invalid = true;
  const ResultDir r = ReadResultDir(dir_, o);
  ASSERT_EQ(r.summary_problems.size(), 1u);
  EXPECT_NE(r.summary_problems[0].find("/groups/arm3 pd a 0/metrics/nmse/mean"), std::string::npos);
  EXPECT_EQ(r.summary_json, good);  // the numbers are the cells'
  // a cell gone from the listing and the directory: the counts disagree
  WriteFileAtomic(file, good.dump());
  fs::remove(dir_ / "cells" / "000000000000000b.json");
  SweepIndex index = SweepIndex::FromJson(ReadJsonFile(dir_ / "sweep.json"), "sweep.json");
  index.cells = {"000000000000000c", "000000000000000a"};
  WriteFileAtomic(dir_ / "sweep.json", index.ToJson().dump(1));
  EXPECT_NE(ErrorOf().find("summary.json: /counts/"), std::string::npos) << ErrorOf();
  o.verify_summary = false;
  o.allow_invalid = false;
  EXPECT_EQ(ReadResultDir(dir_, o).summary_json, good);
}

TEST_F(ResultDirTest, AResultDirectorysOwnFilesAreNoOutput) {
  auto error = [](const fs::path& p) {
    try {
      CheckNotResultFile(p, "--out");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  for (const fs::path& p : {dir_ / "summary.json", dir_ / "sweep.json", dir_ / "cells" / "x.txt",
                            dir_ / "cells", dir_ / "snapshots" / "a" / "b.png", dir_}) {
    EXPECT_NE(error(p).find("--out: "), std::string::npos) << p;
  }
  EXPECT_EQ(error(dir_ / "compare.md"), "no error");
  EXPECT_EQ(error(dir_ / "report"), "no error");
  EXPECT_EQ(error(dir_ / "report" / "summary.json"), "no error");
}

}  // namespace
}  // namespace adb::results
