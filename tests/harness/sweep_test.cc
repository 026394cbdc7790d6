// Tests for harness/sweep.cc.

#include "harness/sweep.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <numeric>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include "common/build_info.h"
#include "common/config_error.h"
#include "common/json_io.h"
#include "results/result_dir.h"
#include "results/series_file.h"
#include "sweep_fakes.h"

namespace adb::harness {
namespace {

using test::FakeOutcome;
using test::FakeRegistry;
using test::FakeResolvers;
using test::SmallSweepDoc;
namespace fs = std::filesystem;
using nlohmann::json;

Sweep ParseDoc(const json& doc) {
  return ParseSweep(doc, "sweep.json", FakeRegistry(), FakeResolvers(), "/assets");
}

SweepOptions Options(const fs::path& dir, int jobs = 2) {
  SweepOptions o;
  o.out_dir = dir;
  o.jobs = jobs;
  o.progress = nullptr;
  return o;
}

// the temporary files WriteFileAtomic leaves when interrupted
std::vector<fs::path> TempFiles(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const fs::path& d : {dir, dir / "cells"}) {
    if (!fs::is_directory(d)) continue;
    for (const auto& e : fs::directory_iterator(d)) {
      if (e.path().filename().string().find(".tmp.") != std::string::npos) out.push_back(e.path());
    }
  }
  return out;
}

// the deterministic part of every cell file, by id: config, status, error, metrics, series
std::map<std::string, json> ResultSet(const fs::path& dir) {
  std::map<std::string, json> out;
  for (const auto& e : fs::directory_iterator(dir / "cells")) {
    const std::string name = e.path().filename().string();
    if (name[0] == '.' || e.path().extension() != ".json") continue;
    const json doc = ReadJsonFile(e.path());
    EXPECT_EQ(name, doc.at("id").get<std::string>() + ".json");
    const json series =
        results::LoadSeries(e.path(), results::CellDocument::FromJson(doc, e.path().string()));
    out[doc.at("id")] = {{"config", doc.at("config")},
                         {"status", doc.at("status")},
                         {"error", doc.at("error")},
                         {"metrics", doc.at("metrics")},
                         {"series", series}};
  }
  return out;
}

// a sweep with ok, diverged and failed cells: 1 × 3 × 1 × 1 × 2
json MixedSweepDoc(bool with_broken) {
  json doc = json::parse(R"({"robots": ["arm3"], "methods": ["pd", "unstable"],
                             "loads": ["a"], "noise": [0], "seeds": [1, 2]})");
  if (with_broken) doc["methods"].push_back("broken");
  return doc;
}

class SweepTest : public test::ScratchDirTest {};

TEST_F(SweepTest, WritesOneCompleteFilePerCell) {
  const Sweep sweep = ParseDoc(SmallSweepDoc());
  const SweepResult r = RunSweep(sweep, FakeOutcome, Options(dir_ / "out"));
  EXPECT_EQ(r.total, 48);
  EXPECT_EQ(r.ok, 48);
  EXPECT_EQ(r.failed + r.diverged + r.resumed, 0);
  EXPECT_EQ(r.ExitCode(), 0);
  EXPECT_TRUE(TempFiles(dir_ / "out").empty());
  for (const SweepCell& c : sweep.cells) {
    const fs::path file = dir_ / "out" / "cells" / (c.spec.id + ".json");
    const json doc = ReadJsonFile(file);
    EXPECT_EQ(doc.at("schema_version"), kSchemaVersion);
    EXPECT_EQ(doc.at("id"), c.spec.id);
    EXPECT_EQ(doc.at("config"), c.spec.config);
    EXPECT_EQ(doc.at("seed"), c.seed);
    EXPECT_EQ(doc.at("labels").at("method"), c.labels.method);
    EXPECT_EQ(doc.at("status"), "ok");
    EXPECT_TRUE(doc.at("error").is_null());
    const CellOutcome expected = FakeOutcome(c.spec);
    EXPECT_EQ(doc.at("metrics"), expected.metrics);
    EXPECT_FALSE(doc.contains("series"));  // in the series file the cell names
    EXPECT_EQ(results::LoadSeries(file, results::CellDocument::FromJson(doc, file.string())),
              expected.series);
    EXPECT_EQ(doc.at("timing"), expected.timing);
    const json& meta = doc.at("meta");
    EXPECT_EQ(meta.at("schema_version"), kSchemaVersion);
    EXPECT_TRUE(meta.at("git").contains("commit"));
    EXPECT_TRUE(meta.at("git").contains("dirty"));
    for (const char* key : {"compiler", "cxx_flags", "build_type", "host", "cpu", "start_time",
                            "duration_s", "adaptbench_version"}) {
      EXPECT_TRUE(meta.contains(key)) << key;
    }
    EXPECT_TRUE(std::regex_match(meta.at("start_time").get<std::string>(),
                                 std::regex(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z)")));
  }
  // the source tree is a git checkout: the commit is known
  const json doc = ReadJsonFile(dir_ / "out" / "cells" / (sweep.cells[0].spec.id + ".json"));
  EXPECT_TRUE(std::regex_match(doc.at("meta").at("git").at("commit").get<std::string>(),
                               std::regex("[0-9a-f]{40}")));
  EXPECT_TRUE(doc.at("meta").at("git").at("dirty").is_boolean());

  // sweep.json and summary.json
  const json s = ReadJsonFile(dir_ / "out" / "sweep.json");
  EXPECT_EQ(s.at("sweep"), sweep.resolved);
  EXPECT_EQ(s.at("sweep_id"), sweep.id);
  EXPECT_EQ(s.at("grid").size(), 48u);
  EXPECT_EQ(s.at("cells").size(), 48u);
  const json summary = ReadJsonFile(dir_ / "out" / "summary.json");
  EXPECT_EQ(summary.at("counts").at("ok"), 48);
  EXPECT_EQ(summary.at("groups").size(), 16u);  // 48 cells / 3 seeds
}

TEST_F(SweepTest, SameConfigGivesByteIdenticalResults) {
  const Sweep sweep = ParseDoc(SmallSweepDoc());
  RunSweep(sweep, FakeOutcome, Options(dir_ / "a", 1));
  RunSweep(sweep, FakeOutcome, Options(dir_ / "b", 2));
  const auto a = ResultSet(dir_ / "a");
  const auto b = ResultSet(dir_ / "b");
  ASSERT_EQ(a.size(), 48u);
  for (const auto& [id, doc] : a) {
    ASSERT_TRUE(b.count(id)) << id;
    EXPECT_EQ(doc.at("metrics").dump(), b.at(id).at("metrics").dump());
    EXPECT_EQ(doc.at("series").dump(), b.at(id).at("series").dump());
  }
  EXPECT_EQ(ReadTextFile(dir_ / "a" / "summary.json"), ReadTextFile(dir_ / "b" / "summary.json"));
}

TEST_F(SweepTest, DivergedCountsAsFinishedFailedExitsOne) {
  const SweepResult r = RunSweep(ParseDoc(MixedSweepDoc(true)), FakeOutcome, Options(dir_ / "m"));
  EXPECT_EQ(r.total, 6);
  EXPECT_EQ(r.ok, 2);
  EXPECT_EQ(r.diverged, 2);
  EXPECT_EQ(r.failed, 2);
  EXPECT_EQ(r.ExitCode(), 1);
  const json summary = ReadJsonFile(dir_ / "m" / "summary.json");
  EXPECT_EQ(summary.at("counts"),
            json::parse(R"({"total": 6, "ok": 2, "diverged": 2, "failed": 2})"));
  ASSERT_EQ(summary.at("failed").size(), 2u);
  EXPECT_EQ(summary.at("failed")[0].at("method"), "broken");
  EXPECT_EQ(summary.at("failed")[0].at("error"), "broken method exploded");
  ASSERT_EQ(summary.at("diverged").size(), 2u);
  EXPECT_EQ(summary.at("diverged")[1].at("seed"), 2);
  // the failed cell's file says why
  const std::string failed_id = summary.at("failed")[0].at("id");
  const json doc = ReadJsonFile(dir_ / "m" / "cells" / (failed_id + ".json"));
  EXPECT_EQ(doc.at("status"), "failed");
  EXPECT_EQ(doc.at("error"), "broken method exploded");
  // statistics only over ok cells; diverged and failed groups are counted
  for (const json& g : summary.at("groups")) {
    if (g.at("method") == "pd") {
      EXPECT_EQ(g.at("metrics").at("nmse").at("n"), 2);
    } else {
      EXPECT_TRUE(g.at("metrics").empty()) << g.dump();
    }
  }

  const SweepResult r2 = RunSweep(ParseDoc(MixedSweepDoc(false)), FakeOutcome, Options(dir_ / "n"));
  EXPECT_EQ(r2.diverged, 2);
  EXPECT_EQ(r2.ExitCode(), 0);
}

TEST_F(SweepTest, ResumeAfterAKillEndsWithTheUninterruptedResultSet) {
  const Sweep sweep = ParseDoc(SmallSweepDoc());
  RunSweep(sweep, FakeOutcome, Options(dir_ / "full"));

  // a child process runs the sweep and dies abruptly in its 20th cell
  constexpr int kKillAt = 20;
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::atomic<int> started{0};
    const CellRunner dying = [&](const CellSpec& c) {
      if (++started == kKillAt) ::_exit(137);
      return FakeOutcome(c);
    };
    try {
      RunSweep(sweep, dying, Options(dir_ / "killed"));
    } catch (...) {
    }
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 137);
  const std::size_t finished = ResultSet(dir_ / "killed").size();
  EXPECT_GE(finished, 1u);
  EXPECT_LT(finished, 48u);
  EXPECT_FALSE(fs::exists(dir_ / "killed" / "summary.json"));

  // resumed: only the unfinished cells run
  std::atomic<int> ran{0};
  SweepOptions o = Options(dir_ / "killed");
  o.resume = true;
  const SweepResult r = RunSweep(
      sweep,
      [&](const CellSpec& c) {
        ++ran;
        return FakeOutcome(c);
      },
      o);
  EXPECT_EQ(r.resumed, static_cast<int>(finished));
  EXPECT_EQ(ran.load(), 48 - static_cast<int>(finished));
  EXPECT_EQ(r.ok, 48);
  EXPECT_EQ(ResultSet(dir_ / "killed"), ResultSet(dir_ / "full"));
  EXPECT_EQ(ReadTextFile(dir_ / "killed" / "summary.json"),
            ReadTextFile(dir_ / "full" / "summary.json"));
}

TEST_F(SweepTest, SigkillDuringWritesLeavesNoPartialCellFile) {
  // big cell files, so that the kill is likely to land in the middle of a write
  const json doc = json::parse(R"({"robots": ["arm3"], "methods": ["pd", "lwpr"],
                                   "loads": ["a", "b"], "noise": [0], "seeds": [1, 2, 3]})");
  const Sweep sweep = ParseDoc(doc);
  const CellRunner big = [](const CellSpec& c) {
    CellOutcome out = FakeOutcome(c);
    std::vector<double> v(40000);
    for (std::size_t i = 0; i < v.size(); ++i)
      v[i] = std::sin(0.001 * i) * c.config.at("seed").get<double>();
    out.series["big"] = v;
    return out;
  };
  RunSweep(sweep, big, Options(dir_ / "full"));

  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    try {
      RunSweep(sweep, big, Options(dir_ / "killed"));
    } catch (...) {
    }
    ::_exit(0);
  }
  // kill it shortly after the first cell file appears
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  bool any = false;
  while (!any && std::chrono::steady_clock::now() < deadline) {
    if (fs::is_directory(dir_ / "killed" / "cells")) {
      for (const auto& e : fs::directory_iterator(dir_ / "killed" / "cells")) {
        if (e.path().filename().string()[0] != '.') any = true;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(15));
  ::kill(pid, SIGKILL);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(any);

  // every visible cell file is complete; temporary files may remain
  const auto partial = ResultSet(dir_ / "killed");
  RecordProperty("cells_before_kill", static_cast<int>(partial.size()));
  RecordProperty("temp_files_after_kill", static_cast<int>(TempFiles(dir_ / "killed").size()));
  const auto full = ResultSet(dir_ / "full");
  for (const auto& [id, d] : partial) EXPECT_EQ(d, full.at(id)) << id;

  SweepOptions o = Options(dir_ / "killed");
  o.resume = true;
  const SweepResult r = RunSweep(sweep, big, o);
  EXPECT_EQ(r.resumed, static_cast<int>(partial.size()));
  EXPECT_EQ(r.ok, 12);
  EXPECT_TRUE(TempFiles(dir_ / "killed").empty());
  EXPECT_EQ(ResultSet(dir_ / "killed"), full);
}

TEST_F(SweepTest, ResumeKeepsOnlyValidFinishedCells) {
  const Sweep sweep = ParseDoc(SmallSweepDoc());
  RunSweep(sweep, FakeOutcome, Options(dir_ / "out"));
  const auto reference = ResultSet(dir_ / "out");
  const fs::path cells = dir_ / "out" / "cells";
  auto file = [&](int k) { return cells / (sweep.cells[k].spec.id + ".json"); };

  // damage four cells in four ways, plant stale temporary files
  const std::string text = ReadTextFile(file(3));
  { std::ofstream(file(3), std::ios::trunc) << text.substr(0, text.size() / 2); }  // truncated
  json edited = ReadJsonFile(file(7));
  edited["config"]["episode"]["duration"] = 99.0;  // not this cell's configuration
  WriteFileAtomic(file(7), edited.dump());
  json failed = ReadJsonFile(file(11));
  failed["status"] = "failed";
  failed["error"] = "an earlier failure";
  WriteFileAtomic(file(11), failed.dump());
  fs::remove(file(40));
  { std::ofstream(cells / ("." + sweep.cells[5].spec.id + ".json.tmp.AbC123")) << "{\"partial"; }
  { std::ofstream(dir_ / "out" / ".summary.json.tmp.XyZ789") << "{"; }
  ASSERT_EQ(TempFiles(dir_ / "out").size(), 2u);

  std::mutex mu;
  std::set<int> ran;
  SweepOptions o = Options(dir_ / "out");
  o.resume = true;
  const SweepResult r = RunSweep(
      sweep,
      [&](const CellSpec& c) {
        const std::lock_guard lock(mu);
        for (const SweepCell& s : sweep.cells) {
          if (s.spec.id == c.id) ran.insert(s.index);
        }
        return FakeOutcome(c);
      },
      o);
  EXPECT_EQ(ran, (std::set<int>{3, 7, 11, 40}));
  EXPECT_EQ(r.resumed, 44);
  EXPECT_EQ(r.ok, 48);
  EXPECT_TRUE(TempFiles(dir_ / "out").empty());
  EXPECT_EQ(ResultSet(dir_ / "out"), reference);
}

TEST_F(SweepTest, ResumeAndMergeRefuseAnotherSchemaVersionWithTheOneMessage) {
  const Sweep sweep = ParseDoc(SmallSweepDoc());
  RunSweep(sweep, FakeOutcome, Options(dir_ / "out"));
  const fs::path cell = dir_ / "out" / "cells" / (sweep.cells[2].spec.id + ".json");
  json doc = ReadJsonFile(cell);
  doc["schema_version"] = 99;
  WriteFileAtomic(cell, doc.dump());
  const std::string want =
      ": /schema_version: 99 is not supported (this adaptbench reads version 3)";
  SweepOptions o = Options(dir_ / "out");
  o.resume = true;
  int ran = 0;
  try {
    RunSweep(
        sweep,
        [&](const CellSpec& c) {
          ++ran;
          return FakeOutcome(c);
        },
        o);
    ADD_FAILURE() << "resume kept going";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), cell.string() + want);
  }
  EXPECT_EQ(ran, 0);
  EXPECT_EQ(ReadJsonFile(cell).at("schema_version"), 99);  // nothing rewritten
  try {
    MergeResults({dir_ / "out"}, dir_ / "merged");
    ADD_FAILURE() << "merged";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), cell.string() + want);
  }
  EXPECT_FALSE(fs::exists(dir_ / "merged"));
  // sweep.json of another version
  doc["schema_version"] = kSchemaVersion;
  WriteFileAtomic(cell, doc.dump());
  json index = ReadJsonFile(dir_ / "out" / "sweep.json");
  index["schema_version"] = 99;
  WriteFileAtomic(dir_ / "out" / "sweep.json", index.dump());
  try {
    MergeResults({dir_ / "out"}, dir_ / "merged");
    ADD_FAILURE() << "merged";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), (dir_ / "out" / "sweep.json").string() + want);
  }
}

TEST_F(SweepTest, ASecondRunIntoALockedDirectoryIsRefused) {
  const Sweep sweep = ParseDoc(MixedSweepDoc(false));
  std::string inner_error;
  std::atomic<bool> tried{false};
  // while the first run works, a second one into the same directory must not start
  const CellRunner nested = [&](const CellSpec& c) {
    if (!tried.exchange(true)) {
      try {
        RunSweep(sweep, FakeOutcome, Options(dir_ / "out", 1));
      } catch (const ConfigError& e) {
        inner_error = e.what();
      }
    }
    return FakeOutcome(c);
  };
  EXPECT_EQ(RunSweep(sweep, nested, Options(dir_ / "out", 1)).ok, 2);
  EXPECT_NE(inner_error.find("is in use by another adaptbench run"), std::string::npos)
      << inner_error;
  // released afterwards
  SweepOptions again = Options(dir_ / "out", 1);
  again.overwrite = true;
  EXPECT_EQ(RunSweep(sweep, FakeOutcome, again).ok, 2);
}

// a directory with results is refused without --resume or --overwrite, and left as it was;
// with --overwrite every cell runs again
TEST_F(SweepTest, ADirectoryWithResultsIsRefusedWithoutResumeOrOverwrite) {
  const Sweep sweep = ParseDoc(SmallSweepDoc());
  RunSweep(sweep, FakeOutcome, Options(dir_ / "out"));
  const std::map<std::string, json> before = ResultSet(dir_ / "out");
  std::atomic<int> ran{0};
  const CellRunner counting = [&](const CellSpec& c) {
    ++ran;
    return FakeOutcome(c);
  };
  try {
    RunSweep(sweep, counting, Options(dir_ / "out"));
    ADD_FAILURE() << "a second run without --resume or --overwrite was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("holds the results of an earlier run (48 cell files)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(ran.load(), 0);
  EXPECT_EQ(ResultSet(dir_ / "out"), before);
  SweepOptions overwrite = Options(dir_ / "out");
  overwrite.overwrite = true;
  const SweepResult r = RunSweep(sweep, counting, overwrite);
  EXPECT_EQ(ran.load(), 48);
  EXPECT_EQ(r.resumed, 0);
  EXPECT_EQ(ResultSet(dir_ / "out"), before);
}

// a stop request (what SIGINT and SIGTERM make) starts no new cell: the finished ones are kept
// and summarised, exit 130, and --resume completes the run to the uninterrupted one's results
TEST_F(SweepTest, AnInterruptedRunStopsCleanlyAndResumes) {
  const Sweep sweep = ParseDoc(SmallSweepDoc());
  RunSweep(sweep, FakeOutcome, Options(dir_ / "full"));
  std::atomic<bool> stop{false};
  std::atomic<int> ran{0};
  SweepOptions options = Options(dir_ / "run", 1);
  options.stop_request = &stop;
  const SweepResult r = RunSweep(
      sweep,
      [&](const CellSpec& c) {
        if (++ran == 5) stop.store(true);
        return FakeOutcome(c);
      },
      options);
  EXPECT_EQ(r.interrupted_by, -1);
  EXPECT_EQ(r.ExitCode(), 130);
  EXPECT_EQ(ran.load(), 5);
  EXPECT_EQ(r.not_run, 43);
  EXPECT_EQ(ResultSet(dir_ / "run").size(), 5u);
  EXPECT_TRUE(TempFiles(dir_ / "run").empty());
  const json summary = ReadJsonFile(dir_ / "run" / "summary.json");
  EXPECT_EQ(summary.at("counts").at("total"), 5) << summary.at("counts").dump();
  // sweep.json says which cells are still to run; readers take them as such, not as lost
  EXPECT_EQ(ReadJsonFile(dir_ / "run" / "sweep.json").at("not_run").size(), 43u);
  const results::ResultDir read = results::ReadResultDir(dir_ / "run");
  EXPECT_EQ(read.cells.size(), 5u);
  EXPECT_EQ(read.not_run.size(), 43u);
  EXPECT_TRUE(read.unreadable.empty());
  SweepOptions resume = Options(dir_ / "run");
  resume.resume = true;
  const SweepResult r2 = RunSweep(sweep, FakeOutcome, resume);
  EXPECT_EQ(r2.resumed, 5);
  EXPECT_EQ(r2.interrupted_by, 0);
  EXPECT_EQ(ResultSet(dir_ / "run"), ResultSet(dir_ / "full"));
  EXPECT_FALSE(ReadJsonFile(dir_ / "run" / "sweep.json").contains("not_run"));
}

// --resume into a directory of another configuration (here a longer episode) sets its cells
// aside instead of mixing them in
TEST_F(SweepTest, ResumeSetsAsideTheCellsOfAnotherConfiguration) {
  RunSweep(ParseDoc(SmallSweepDoc()), FakeOutcome, Options(dir_ / "out"));
  json changed = SmallSweepDoc();
  changed["episode"] = {{"duration", 3.0}};
  const Sweep sweep = ParseDoc(changed);
  SweepOptions resume = Options(dir_ / "out");
  resume.resume = true;
  const SweepResult r = RunSweep(sweep, FakeOutcome, resume);
  EXPECT_EQ(r.set_aside, 48);
  EXPECT_EQ(r.resumed, 0);
  EXPECT_EQ(r.set_aside_dir, dir_ / "out" / "set_aside");
  const std::map<std::string, json> cells = ResultSet(dir_ / "out");
  ASSERT_EQ(cells.size(), 48u);
  for (const auto& [id, c] : cells) EXPECT_EQ(c.at("config").at("episode"), changed["episode"]);
  int aside = 0;
  for (const auto& e : fs::directory_iterator(dir_ / "out" / "set_aside")) {
    aside += e.path().extension() == ".json" ? 1 : 0;
  }
  EXPECT_EQ(aside, 48);
}

TEST_F(SweepTest, ShardUnionEqualsTheFullSweepAndMergeRebuildsIt) {
  const Sweep sweep = ParseDoc(SmallSweepDoc());
  RunSweep(sweep, FakeOutcome, Options(dir_ / "full"));
  std::vector<fs::path> shards;
  std::multiset<std::string> listed;
  std::map<std::string, json> files;
  for (int i = 0; i < 3; ++i) {
    SweepOptions o = Options(dir_ / ("shard" + std::to_string(i)));
    o.shard = {i, 3};
    const SweepResult r = RunSweep(sweep, FakeOutcome, o);
    EXPECT_EQ(r.total, 16);
    shards.push_back(o.out_dir);
    const json shard_sweep = ReadJsonFile(o.out_dir / "sweep.json");
    for (const json& id : shard_sweep.at("cells")) listed.insert(id.get<std::string>());
    // a shard's grid is its own cells, at their positions in the whole grid
    ASSERT_EQ(shard_sweep.at("grid").size(), 16u);
    for (const json& g : shard_sweep.at("grid")) EXPECT_EQ(g.at("index").get<int>() % 3, i);
    for (const auto& [id, d] : ResultSet(o.out_dir)) {
      EXPECT_EQ(files.count(id), 0u) << "cell " << id << " in two shards";
      files[id] = d;
    }
  }
  const auto full = ResultSet(dir_ / "full");
  EXPECT_EQ(files, full);
  EXPECT_EQ(listed.size(), 48u);
  for (const SweepCell& c : sweep.cells) EXPECT_EQ(listed.count(c.spec.id), 1u);

  // the merge: the union, and the full sweep's summary
  const SweepResult m = MergeResults(shards, dir_ / "merged");
  EXPECT_EQ(m.total, 48);
  EXPECT_EQ(m.ok, 48);
  EXPECT_EQ(ResultSet(dir_ / "merged"), full);
  EXPECT_EQ(ReadTextFile(dir_ / "merged" / "summary.json"),
            ReadTextFile(dir_ / "full" / "summary.json"));
  const json merged = ReadJsonFile(dir_ / "merged" / "sweep.json");
  EXPECT_EQ(merged.at("sweep"), sweep.resolved);
  EXPECT_EQ(merged.at("cells"), ReadJsonFile(dir_ / "full" / "sweep.json").at("cells"));
  // the shards' grids put back together in grid order: the full run's grid
  EXPECT_EQ(merged.at("grid"), ReadJsonFile(dir_ / "full" / "sweep.json").at("grid"));
  EXPECT_EQ(merged.at("merged_from").size(), 3u);
}

// cells whose method does not apply to their load: never handed to the runner, listed with their
// reason in sweep.json and summary.json by the shard that holds them, not counted as cells or
// failures, and the merge of the shards lists them all once
TEST_F(SweepTest, NotApplicableCellsAreListedPerShardAndMerged) {
  MethodRegistry registry = FakeRegistry();
  MethodInfo mm;
  mm.name = "mm";
  mm.description = "applies to switch_2 only";
  mm.make = [](const MethodContext&) -> std::unique_ptr<Method> { return nullptr; };
  mm.applicability = [](const json&, const json& load) {
    return load.value("name", "") == "switch_2" ? std::string() : std::string("not this load");
  };
  registry.Register(mm);
  json doc = SmallSweepDoc();
  doc["methods"] = {"pd", "mm"};
  const Sweep sweep = ParseSweep(doc, "sweep.json", registry, FakeResolvers(), "/assets");
  ASSERT_EQ(sweep.not_applicable.size(), 12u);  // mm on static_1kg: 2 robots, 2 noise, 3 seeds
  const CellRunner runner = [](const CellSpec& c) {
    EXPECT_FALSE(c.config["method"]["name"] == "mm" && c.config["load"]["name"] == "static_1kg");
    return FakeOutcome(c);
  };
  std::vector<fs::path> shards;
  int listed = 0;
  for (int i = 0; i < 2; ++i) {
    SweepOptions o = Options(dir_ / ("na" + std::to_string(i)));
    o.shard = {i, 2};
    const SweepResult r = RunSweep(sweep, runner, o);
    EXPECT_EQ(r.failed, 0);
    EXPECT_EQ(r.total + r.not_applicable, 24);
    listed += r.not_applicable;
    const json index = ReadJsonFile(o.out_dir / "sweep.json");
    EXPECT_EQ(index.at("grid").size(), 24u);  // the shard's own cells, those not applicable too
    for (const json& na : index.at("not_applicable")) {
      EXPECT_EQ(na.at("reason"), "not this load");
      EXPECT_EQ(na.at("index").get<int>() % 2, i);
      EXPECT_FALSE(fs::exists(o.out_dir / "cells" / (na.at("id").get<std::string>() + ".json")));
    }
    const json summary = ReadJsonFile(o.out_dir / "summary.json");
    EXPECT_EQ(summary.at("counts").at("not_applicable"), r.not_applicable);
    EXPECT_EQ(summary.at("counts").at("total"), r.total);
    EXPECT_EQ(summary.at("counts").at("failed"), 0);
    shards.push_back(o.out_dir);
  }
  EXPECT_EQ(listed, 12);
  const SweepResult m = MergeResults(shards, dir_ / "na_merged");
  EXPECT_EQ(m.total, 36);
  EXPECT_EQ(m.failed, 0);
  EXPECT_EQ(m.not_applicable, 12);
  const json summary = ReadJsonFile(dir_ / "na_merged" / "summary.json");
  EXPECT_EQ(summary.at("counts").at("not_applicable"), 12);
  // one group per (robot, noise): its three seeds
  ASSERT_EQ(summary.at("not_applicable").size(), 4u);
  for (const json& g : summary.at("not_applicable")) {
    EXPECT_EQ(g.at("method"), "mm");
    EXPECT_EQ(g.at("load"), "static_1kg");
    EXPECT_EQ(g.at("seeds").size(), 3u);
  }
}

TEST_F(SweepTest, MergeRejectsConflictsAndPrefersFinishedCopies) {
  const Sweep sweep = ParseDoc(MixedSweepDoc(false));
  RunSweep(sweep, FakeOutcome, Options(dir_ / "a"));
  RunSweep(sweep, FakeOutcome, Options(dir_ / "b"));
  const fs::path cell_b = dir_ / "b" / "cells" / (sweep.cells[0].spec.id + ".json");

  // identical duplicates: kept once
  EXPECT_EQ(MergeResults({dir_ / "a", dir_ / "b"}, dir_ / "ab").total, 4);

  // a failed copy loses against a finished one, in either order
  json doc = ReadJsonFile(cell_b);
  doc["status"] = "failed";
  doc["error"] = "an earlier failure";
  doc["metrics"] = json::object();
  WriteFileAtomic(cell_b, doc.dump());
  fs::remove(dir_ / "b" / "summary.json");  // else it disagrees with the edited cell
  for (const auto& inputs : {std::vector<fs::path>{dir_ / "a", dir_ / "b"},
                             std::vector<fs::path>{dir_ / "b", dir_ / "a"}}) {
    fs::remove_all(dir_ / "out");
    const SweepResult r = MergeResults(inputs, dir_ / "out");
    EXPECT_EQ(r.failed, 0);
    EXPECT_EQ(r.ok, 2);
  }

  // finished copies that differ: an error naming both, nothing written
  doc["status"] = "ok";
  doc["error"] = nullptr;
  doc["metrics"] = FakeOutcome(sweep.cells[0].spec).metrics;
  doc["metrics"]["summary"]["nmse"] = 123.0;
  WriteFileAtomic(cell_b, doc.dump());
  try {
    MergeResults({dir_ / "a", dir_ / "b"}, dir_ / "conflict");
    ADD_FAILURE() << "no conflict reported";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("conflicts with"), std::string::npos) << e.what();
    EXPECT_EQ(e.file(), cell_b.string());
  }
  EXPECT_FALSE(fs::exists(dir_ / "conflict"));

  // a listed cell that is missing, or a directory that is no result set
  fs::remove(cell_b);
  EXPECT_THROW(MergeResults({dir_ / "a", dir_ / "b"}, dir_ / "missing"), ConfigError);
  EXPECT_THROW(MergeResults({dir_ / "a", dir_ / "nowhere"}, dir_ / "missing"), ConfigError);
  EXPECT_FALSE(fs::exists(dir_ / "missing"));
}

TEST_F(SweepTest, MergeRejectsOneCellUnderTwoConfigurations) {
  // the same sweep with another episode setting: same labels and seeds, other ids
  json other = MixedSweepDoc(false);
  other["episode"] = {{"duration", 5.0}};
  RunSweep(ParseDoc(MixedSweepDoc(false)), FakeOutcome, Options(dir_ / "a"));
  RunSweep(ParseDoc(other), FakeOutcome, Options(dir_ / "b"));
  try {
    MergeResults({dir_ / "a", dir_ / "b"}, dir_ / "out");
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    // one group, two configurations: named by the first differing field
    EXPECT_NE(std::string(e.what()).find("/config/episode/duration: is "), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("the inputs ran different configurations"),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

TEST_F(SweepTest, MergeOfDifferentSweepsIsTheirUnion) {
  RunSweep(ParseDoc(MixedSweepDoc(false)), FakeOutcome, Options(dir_ / "a"));
  RunSweep(ParseDoc(SmallSweepDoc()), FakeOutcome, Options(dir_ / "b"));
  const SweepResult r = MergeResults({dir_ / "a", dir_ / "b"}, dir_ / "out");
  EXPECT_EQ(r.total, 4 + 48);
  EXPECT_EQ(r.diverged, 2);
  const json merged = ReadJsonFile(dir_ / "out" / "sweep.json");
  EXPECT_TRUE(merged.at("sweep").is_null());
  EXPECT_TRUE(merged.at("sweep_id").is_null());
  EXPECT_EQ(merged.at("cells").size(), 52u);
}

TEST_F(SweepTest, BadInputWritesNothing) {
  const auto registry = FakeRegistry();
  const auto resolvers = FakeResolvers();
  std::atomic<int> ran{0};
  const CellRunner counting = [&](const CellSpec& c) {
    ++ran;
    return FakeOutcome(c);
  };
  const std::pair<const char*, const char*> cases[] = {
      {"unknown key", R"({"robots": ["arm3"], "methods": ["pd"], "loads": ["a"], "noise": [0],
                          "seeds": [1], "extra": 1})"},
      {"unknown method", R"({"robots": ["arm3"], "methods": ["nope"], "loads": ["a"],
                             "noise": [0], "seeds": [1]})"},
      {"negative noise", R"({"robots": ["arm3"], "methods": ["pd"], "loads": ["a"],
                             "noise": [-1], "seeds": [1]})"},
      {"empty axis", R"({"robots": [], "methods": ["pd"], "loads": ["a"], "noise": [0],
                         "seeds": [1]})"},
      {"bad seeds", R"({"robots": ["arm3"], "methods": ["pd"], "loads": ["a"], "noise": [0],
                        "seeds": [1, 1]})"},
      {"malformed JSON", R"({"robots": ["arm3"],)"},
  };
  for (const auto& [what, text] : cases) {
    SCOPED_TRACE(what);
    const fs::path file = dir_ / "bad.json";
    { std::ofstream(file, std::ios::trunc) << text; }
    EXPECT_THROW(
        RunSweepFile(file, registry, resolvers, "/assets", counting, Options(dir_ / "out")),
        ConfigError);
    EXPECT_FALSE(fs::exists(dir_ / "out"));
  }
  EXPECT_THROW(RunSweepFile(dir_ / "missing.json", registry, resolvers, "/assets", counting,
                            Options(dir_ / "out")),
               ConfigError);
  EXPECT_FALSE(fs::exists(dir_ / "out"));
  EXPECT_EQ(ran.load(), 0);

  // an output path that is a file
  const fs::path good = WriteDoc("good.json", MixedSweepDoc(false));
  { std::ofstream(dir_ / "afile") << "x"; }
  try {
    RunSweepFile(good, registry, resolvers, "/assets", counting, Options(dir_ / "afile"));
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.path(), "--out");
  }
  EXPECT_EQ(ran.load(), 0);
  // and a good one runs
  EXPECT_EQ(
      RunSweepFile(good, registry, resolvers, "/assets", counting, Options(dir_ / "out")).total, 4);
  EXPECT_EQ(ran.load(), 4);
}

// a fake cost model: lwpr dearer than pd, iiwa14 than arm3, noise a little dearer
double FakeCost(const json& config) {
  double cost = config.at("method").at("name") == "lwpr" ? 10.0 : 1.0;
  if (config.at("robot").at("name") == "iiwa14") cost *= 3.0;
  return cost + config.at("noise").at("q").get<double>();
}

// the ids of the cells in the order the runner was given them
struct RecordingRunner {
  std::shared_ptr<std::vector<std::string>> order = std::make_shared<std::vector<std::string>>();
  std::shared_ptr<std::mutex> mu = std::make_shared<std::mutex>();
  CellOutcome operator()(const CellSpec& c) const {
    {
      const std::lock_guard lock(*mu);
      order->push_back(c.id);
    }
    return FakeOutcome(c);
  }
};

TEST_F(SweepTest, CellsStartLongestExpectedFirst) {
  const Sweep sweep = ParseDoc(SmallSweepDoc());
  std::vector<std::size_t> expected(sweep.cells.size());
  std::iota(expected.begin(), expected.end(), std::size_t{0});
  std::stable_sort(expected.begin(), expected.end(), [&](std::size_t a, std::size_t b) {
    return FakeCost(sweep.cells[a].spec.config) > FakeCost(sweep.cells[b].spec.config);
  });
  const RecordingRunner runner;
  SweepOptions o = Options(dir_ / "out", 1);
  o.cost_model = FakeCost;
  RunSweep(sweep, runner, o);
  ASSERT_EQ(runner.order->size(), 48u);
  for (std::size_t k = 0; k < expected.size(); ++k) {
    EXPECT_EQ((*runner.order)[k], sweep.cells[expected[k]].spec.id) << k;
  }
  // iiwa14 lwpr with noise first, arm3 pd without noise last (in grid order within a cost)
  EXPECT_EQ((*runner.order)[0], sweep.cells[39].spec.id);
  EXPECT_EQ(runner.order->back(), sweep.cells[8].spec.id);
  // the results do not depend on the order: the same files as a run in grid order
  SweepOptions grid_order = Options(dir_ / "grid", 2);
  grid_order.cost_model = [](const json&) { return 1.0; };
  RunSweep(sweep, FakeOutcome, grid_order);
  EXPECT_EQ(ResultSet(dir_ / "out"), ResultSet(dir_ / "grid"));
}

TEST_F(SweepTest, CostsRecordedInTheDirectoryOverrideTheEstimate) {
  const Sweep sweep = ParseDoc(SmallSweepDoc());
  SweepOptions o = Options(dir_ / "out", 1);
  o.cost_model = FakeCost;
  RunSweep(sweep, FakeOutcome, o);
  // an earlier run recorded costs that rise with the grid index, against the model's order
  for (std::size_t i = 0; i < sweep.cells.size(); ++i) {
    const fs::path f = dir_ / "out" / "cells" / (sweep.cells[i].spec.id + ".json");
    json doc = ReadJsonFile(f);
    doc["timing"]["cpu_s"] = static_cast<double>(i + 1);
    WriteFileAtomic(f, doc.dump());
  }
  const RecordingRunner runner;
  o.overwrite = true;  // the costs are read before the files are removed
  RunSweep(sweep, runner, o);
  ASSERT_EQ(runner.order->size(), 48u);
  for (std::size_t k = 0; k < 48; ++k) {
    EXPECT_EQ((*runner.order)[k], sweep.cells[47 - k].spec.id) << k;
  }
  // with one cell's cost recorded, the other cells of its robot and method are scaled alike:
  // arm3 pd (estimated cheapest) recorded 1000 times its estimate goes first
  for (const SweepCell& c : sweep.cells) {
    const fs::path f = dir_ / "out" / "cells" / (c.spec.id + ".json");
    json doc = ReadJsonFile(f);
    doc["timing"].erase("cpu_s");
    if (c.index == 0) doc["timing"]["cpu_s"] = 1000.0 * FakeCost(c.spec.config);
    WriteFileAtomic(f, doc.dump());
  }
  const RecordingRunner scaled;
  RunSweep(sweep, scaled, o);
  ASSERT_EQ(scaled.order->size(), 48u);
  for (std::size_t k = 0; k < 12; ++k) {
    bool arm3_pd = false;
    for (const SweepCell& d : sweep.cells) {
      if (d.spec.id == (*scaled.order)[k]) {
        arm3_pd = d.labels.robot == "arm3" && d.labels.method == "pd";
      }
    }
    EXPECT_TRUE(arm3_pd) << k;
  }
}

TEST_F(SweepTest, TheRunRecordsItsParallelEfficiency) {
  const Sweep sweep = ParseDoc(SmallSweepDoc());
  // cells that report a CPU time of 0.01 s each
  const CellRunner runner = [](const CellSpec& c) {
    CellOutcome out = FakeOutcome(c);
    out.timing["cpu_s"] = 0.01;
    return out;
  };
  const SweepResult r = RunSweep(sweep, runner, Options(dir_ / "out", 2));
  EXPECT_EQ(r.jobs, 2);
  EXPECT_EQ(r.ran, 48);
  EXPECT_NEAR(r.ran_cpu_s, 0.48, 1e-9);
  EXPECT_GT(r.wall_s, 0.0);
  EXPECT_DOUBLE_EQ(r.parallel_efficiency, r.ran_cpu_s / (r.wall_s * 2));
  const json run = ReadJsonFile(dir_ / "out" / "sweep.json").at("run");
  EXPECT_EQ(run.at("jobs"), 2);
  EXPECT_EQ(run.at("cells_run"), 48);
  EXPECT_DOUBLE_EQ(run.at("cpu_s").get<double>(), r.ran_cpu_s);
  EXPECT_DOUBLE_EQ(run.at("parallel_efficiency").get<double>(), r.parallel_efficiency);
  // a resumed run that runs nothing has no efficiency
  SweepOptions resume = Options(dir_ / "out", 2);
  resume.resume = true;
  const SweepResult again = RunSweep(sweep, runner, resume);
  EXPECT_EQ(again.ran, 0);
  EXPECT_TRUE(
      ReadJsonFile(dir_ / "out" / "sweep.json").at("run").at("parallel_efficiency").is_null());
}

TEST_F(SweepTest, ProgressPrintsOneLinePerCellWhenNotATerminal) {
  const fs::path log = dir_ / "progress.txt";
  std::FILE* f = std::fopen(log.c_str(), "w");
  ASSERT_NE(f, nullptr);
  SweepOptions o = Options(dir_ / "out");
  o.progress = f;
  o.progress_mode = ProgressMode::kAuto;  // a file is not a terminal
  RunSweep(ParseDoc(MixedSweepDoc(true)), FakeOutcome, o);
  std::fclose(f);
  std::istringstream in(ReadTextFile(log));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "sweep: 6 cells to run, 0 kept from an earlier run");
  const std::regex cell_line(
      R"(\[(\d)/6\] (ok|diverged|failed) +[0-9a-f]{16} arm3 (pd|unstable|broken) a 0 seed [12] )"
      R"(\(\d+\.\ds\) \| failed \d \| elapsed \d+\.\ds \| ETA \d+\.\ds)");
  int cells = 0, errors = 0;
  std::set<int> done;
  while (std::getline(in, line)) {
    std::smatch m;
    if (std::regex_match(line, m, cell_line)) {
      ++cells;
      done.insert(std::stoi(m[1]));
    } else {
      EXPECT_TRUE(line == "    broken method exploded" ||
                  line == "    joint 2 velocity beyond limit at t = 0.4 s")
          << line;
      ++errors;
    }
  }
  EXPECT_EQ(cells, 6);
  EXPECT_EQ(errors, 4);
  EXPECT_EQ(done, (std::set<int>{1, 2, 3, 4, 5, 6}));
}

TEST_F(SweepTest, ProgressRefreshesOneLineOnATerminal) {
  const fs::path log = dir_ / "progress.txt";
  std::FILE* f = std::fopen(log.c_str(), "w");
  ASSERT_NE(f, nullptr);
  SweepOptions o = Options(dir_ / "out");
  o.progress = f;
  o.progress_mode = ProgressMode::kRefresh;
  RunSweep(ParseDoc(MixedSweepDoc(true)), FakeOutcome, o);
  std::fclose(f);
  const std::string text = ReadTextFile(log);
  // a header line, then one line rewritten in place; diverged and failed cells keep a line each
  std::istringstream in(text);
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(in, line)) lines.push_back(line);
  ASSERT_EQ(lines.size(), 1u + 4u + 1u) << text;
  EXPECT_EQ(lines[0], "sweep: 6 cells to run, 0 kept from an earlier run");
  int kept = 0;
  for (std::size_t i = 1; i + 1 < lines.size(); ++i) {
    const std::size_t last = lines[i].rfind("\r\x1b[K");
    ASSERT_NE(last, std::string::npos) << lines[i];
    const std::string shown = lines[i].substr(last + 4);
    EXPECT_TRUE(std::regex_match(shown, std::regex("(diverged|failed) [0-9a-f]{16} arm3 .*")))
        << shown;
    ++kept;
  }
  EXPECT_EQ(kept, 4);
  const std::string& final_line = lines.back();
  EXPECT_TRUE(std::regex_search(
      final_line, std::regex(R"(\r\x1b\[K\[6/6\] failed 2 \| elapsed [0-9.]+s \| ETA 0\.0s$)")))
      << final_line;
  EXPECT_EQ(text.back(), '\n');
}

// runs the schema validator on result directories (stdout and stderr into `log`); its exit status
int ValidateSchema(const std::vector<fs::path>& dirs, const fs::path& log, bool per_dir = false) {
  std::string cmd = std::string("python3 ") + std::string(build::SourceDir()) +
                    "/tests/harness/validate_schema.py";
  if (per_dir) cmd += " --per-dir";
  for (const fs::path& d : dirs) cmd += " '" + d.string() + "'";
  cmd += " >'" + log.string() + "' 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST_F(SweepTest, OutputsValidateAgainstTheJsonSchemas) {
  const Sweep sweep = ParseDoc(MixedSweepDoc(true));
  RunSweep(sweep, FakeOutcome, Options(dir_ / "run"));
  SweepOptions o = Options(dir_ / "shard");
  o.shard = {1, 2};
  RunSweep(ParseDoc(SmallSweepDoc()), FakeOutcome, o);
  MergeResults({dir_ / "run", dir_ / "shard"}, dir_ / "merged");
  const fs::path log = dir_ / "validate.log";

  // copies of the mixed run, each broken in one way the schemas forbid
  const std::string cell_name = sweep.cells[0].spec.id + ".json";
  const std::pair<const char*, std::function<void(json*)>> cell_breakages[] = {
      {"unknown status", [](json* d) { (*d)["status"] = "weird"; }},
      {"error on an ok cell", [](json* d) { (*d)["error"] = "oops"; }},
      {"a string metric", [](json* d) { (*d)["metrics"]["summary"]["nmse"] = "low"; }},
      {"an unknown key", [](json* d) { (*d)["extra"] = 1; }},
      {"another schema version", [](json* d) { (*d)["schema_version"] = 1; }},
      {"no meta", [](json* d) { d->erase("meta"); }},
      {"a short id", [](json* d) { (*d)["id"] = "abc"; }},
  };
  std::vector<fs::path> dirs = {dir_ / "run", dir_ / "shard", dir_ / "merged"};
  std::vector<std::string> expected = {"valid", "valid", "valid"};
  int k = 0;
  for (const auto& [what, breakage] : cell_breakages) {
    const fs::path bad_dir = dir_ / ("bad" + std::to_string(k++));
    fs::copy(dir_ / "run", bad_dir, fs::copy_options::recursive);
    json doc = ReadJsonFile(bad_dir / "cells" / cell_name);
    breakage(&doc);
    WriteFileAtomic(bad_dir / "cells" / cell_name, doc.dump());
    dirs.push_back(bad_dir);
    expected.push_back(std::string("invalid: ") + what);
  }
  const fs::path bad_summary = dir_ / "bad_summary";
  fs::copy(dir_ / "run", bad_summary, fs::copy_options::recursive);
  json summary = ReadJsonFile(bad_summary / "summary.json");
  summary["groups"][0]["metrics"]["nmse"]["ci95"] = {1.0};
  WriteFileAtomic(bad_summary / "summary.json", summary.dump());
  dirs.push_back(bad_summary);
  expected.push_back("invalid: a one-sided ci95");

  EXPECT_EQ(ValidateSchema(dirs, log, true), 1);
  std::istringstream in(ReadTextFile(log));
  std::map<std::string, std::string> verdict;
  std::string line;
  while (std::getline(in, line)) {
    const std::size_t space = line.find(' ');
    if (line.rfind("valid ", 0) == 0 || line.rfind("invalid ", 0) == 0) {
      verdict[line.substr(space + 1)] = line.substr(0, space);
    }
  }
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    const std::string want = expected[i].substr(0, expected[i].find(':'));
    EXPECT_EQ(verdict[dirs[i].string()], want) << expected[i] << "\n" << ReadTextFile(log);
  }
}

}  // namespace
}  // namespace adb::harness
