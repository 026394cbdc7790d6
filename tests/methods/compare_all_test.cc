// Tests for assets/sweeps/compare-all.json and its nightly version: the grid parses and plans
// with exactly the expected not-applicable combinations; a small version runs end to end with
// the cells' costs, the not-applicable cells listed and never failed.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <tuple>

#include "common/json_io.h"
#include "fixture.h"
#include "harness/episode.h"
#include "harness/schedule.h"
#include "harness/sweep.h"
#include "harness/sweep_config.h"
#include "methods/builtin.h"
#include "results/result_dir.h"

namespace adb::methods {
namespace {

namespace fs = std::filesystem;
using harness::Sweep;
using harness::SweepCell;
using nlohmann::json;

Sweep LoadSweep(const std::string& name) {
  const harness::MethodRegistry& registry = BuiltinMethods();
  return harness::LoadSweepFile(test::AssetsDir() + "/sweeps/" + name, registry,
                                harness::BuiltinSweepResolvers(registry), test::AssetsDir());
}

// (robot, method, load) of every not-applicable cell, and the reasons per (method, load)
using Combination = std::tuple<std::string, std::string, std::string>;

std::set<Combination> NotApplicable(
    const Sweep& sweep,
    std::map<std::pair<std::string, std::string>, std::set<std::string>>* reasons) {
  std::set<Combination> out;
  for (const SweepCell& c : sweep.not_applicable) {
    out.insert({c.labels.robot, c.labels.method, c.labels.load});
    (*reasons)[{c.labels.method, c.labels.load}].insert(c.not_applicable);
  }
  return out;
}

// the discrete-context methods apply to switching among their labeled contexts only (em-separation
// needs that switching to separate them), spgp-test to one test condition only (the sudden switch)
std::set<Combination> ExpectedNotApplicable() {
  const std::map<std::string, std::vector<std::string>> by_method = {
      {"multi-model",
       {"compare_random_load", "compare_sudden_novel", "compare_switch_novel", "compare_drifting"}},
      {"em-separation",
       {"compare_random_load", "compare_sudden_novel", "compare_switch_novel", "compare_drifting"}},
      {"spgp-test",
       {"compare_random_load", "compare_switch_trained", "compare_switch_novel",
        "compare_drifting"}},
  };
  std::set<Combination> out;
  for (const char* robot : {"arm3", "iiwa14"}) {
    for (const auto& [method, loads] : by_method) {
      for (const std::string& load : loads) out.insert({robot, method, load});
    }
  }
  return out;
}

void ExpectPlan(const Sweep& sweep, std::size_t noise_levels, std::size_t seeds) {
  const std::size_t per_combination = noise_levels * seeds;
  // 2 robots x 11 methods x 5 loads
  // the grid plans every cell, the not-applicable ones included
  EXPECT_EQ(sweep.cells.size(), 2u * 11 * 5 * per_combination);
  std::map<std::pair<std::string, std::string>, std::set<std::string>> reasons;
  const std::set<Combination> na = NotApplicable(sweep, &reasons);
  EXPECT_EQ(na, ExpectedNotApplicable());
  EXPECT_EQ(sweep.not_applicable.size(), ExpectedNotApplicable().size() * per_combination);
  // one reason per (method, load), the plug-in's own words
  for (const auto& [key, r] : reasons) {
    SCOPED_TRACE(key.first + " on " + key.second);
    ASSERT_EQ(r.size(), 1u);
    EXPECT_FALSE(r.begin()->empty());
  }
  EXPECT_EQ(*reasons.at({"multi-model", "compare_drifting"}).begin(),
            "works on discrete contexts; the continuous load schedule has none");
  EXPECT_EQ(*reasons.at({"multi-model", "compare_sudden_novel"}).begin(),
            "has models of its labeled contexts only; the load's context 'novel_box_1.5kg' is "
            "not one of them");
  // a grid cell is not applicable exactly when its (robot, method, load) is, and the listed
  // ones are the grid's
  std::set<int> positions;
  for (const SweepCell& c : sweep.cells) {
    EXPECT_EQ(c.not_applicable.empty(),
              na.count({c.labels.robot, c.labels.method, c.labels.load}) == 0);
    if (!c.not_applicable.empty()) positions.insert(c.index);
  }
  for (const SweepCell& c : sweep.not_applicable) EXPECT_EQ(positions.count(c.index), 1u);
  EXPECT_EQ(positions.size(), sweep.not_applicable.size());
}

TEST(CompareAllTest, SweepParsesAndPlansTheNotApplicableCombinations) {
  const Sweep sweep = LoadSweep("compare-all.json");
  EXPECT_EQ(sweep.name, "compare-all");
  ExpectPlan(sweep, 3, 5);
  // every method on the shared payloads: no method trains on a novel load
  for (const json& m : sweep.resolved["methods"]) {
    for (const char* key : {"contexts", "reference_loads", "conditions"}) {
      if (!m["params"].contains(key)) continue;
      for (const json& p : m["params"][key]) {
        EXPECT_EQ(p["name"].get<std::string>().rfind("novel_", 0), std::string::npos)
            << m["label"] << " " << key;
      }
    }
  }
}

// the scheduler's cost model knows every built-in method (its rates measured on this sweep and
// the default one), so that no cell is scheduled on a guess
TEST(CompareAllTest, TheCostModelHasARateForEveryBuiltinMethod) {
  for (const std::string& name : BuiltinMethods().Names()) {
    EXPECT_TRUE(harness::HasMeasuredRate(name)) << name;
  }
}

TEST(CompareAllTest, NightlyVersionIsTheSameGridReduced) {
  const Sweep full = LoadSweep("compare-all.json");
  const Sweep nightly = LoadSweep("compare-all-nightly.json");
  ExpectPlan(nightly, nightly.resolved["noise"].size(), nightly.resolved["seeds"].size());
  EXPECT_LT(nightly.resolved["noise"].size(), full.resolved["noise"].size());
  EXPECT_LT(nightly.resolved["seeds"].size(), full.resolved["seeds"].size());
  // the same methods, loads and episode: a regression of any method shows in the history
  EXPECT_EQ(nightly.resolved["methods"], full.resolved["methods"]);
  EXPECT_EQ(nightly.resolved["loads"], full.resolved["loads"]);
  EXPECT_EQ(nightly.resolved["robots"], full.resolved["robots"]);
  EXPECT_EQ(nightly.resolved["episode"], full.resolved["episode"]);
}

const json& Costs(const results::CellDocument& doc) { return doc.costs; }

// a small version: tiny episodes, one seed, a few methods with one not-applicable pair
TEST(CompareAllTest, SmallVersionRunsEndToEndWithCosts) {
  json doc = ReadJsonFile(test::AssetsDir() + "/sweeps/compare-all.json");
  json methods = json::array();
  for (const json& m : doc["methods"]) {
    const std::string name = m.is_string() ? m.get<std::string>() : m["name"].get<std::string>();
    if (name == "pd" || name == "oracle" || name == "lwpr" || name == "multi-model" ||
        name == "augmented") {
      methods.push_back(m);
    }
  }
  doc["name"] = "compare-all-small";
  doc["robots"] = {"arm3"};
  doc["methods"] = methods;
  doc["loads"] = {"compare_switch_trained", "compare_drifting"};
  doc["noise"] = {0.001};
  doc["seeds"] = json::array({std::uint64_t{1}});
  doc["episode"] = {
      {"iterations", 2}, {"pd_iterations", 1}, {"training_iterations", 1}, {"series_points", 100}};
  const harness::MethodRegistry& registry = BuiltinMethods();
  const Sweep sweep =
      harness::ParseSweep(doc, "compare-all-small.json", registry,
                          harness::BuiltinSweepResolvers(registry), test::AssetsDir());
  ASSERT_EQ(sweep.cells.size(), 10u);  // the grid, the not-applicable cell included
  ASSERT_EQ(sweep.not_applicable.size(), 1u);
  EXPECT_EQ(sweep.not_applicable[0].labels.method, "multi-model");
  EXPECT_EQ(sweep.not_applicable[0].labels.load, "compare_drifting");

  const fs::path out =
      fs::temp_directory_path() / ("adb_compare_all_" + std::to_string(::getpid()));
  fs::remove_all(out);
  harness::SweepOptions options;
  options.out_dir = out / "run";
  options.jobs = 2;
  options.progress = nullptr;
  const harness::SweepResult result = harness::RunSweep(
      sweep, [&](const harness::CellSpec& c) { return harness::RunEpisode(c, registry); }, options);
  EXPECT_EQ(result.total, 9);
  EXPECT_EQ(result.failed, 0);
  EXPECT_EQ(result.not_applicable, 1);
  EXPECT_EQ(result.ExitCode(), 0);

  // sweep.json and summary.json list the not-applicable cell with its reason; it has no file
  for (const fs::path& dir : {out / "run", out / "merged"}) {
    SCOPED_TRACE(dir.string());
    if (dir == out / "merged") {
      const harness::SweepResult merged = harness::MergeResults({out / "run"}, dir);
      EXPECT_EQ(merged.failed, 0);
      EXPECT_EQ(merged.not_applicable, 1);
    }
    const results::ResultDir rd = results::ReadResultDir(dir);
    ASSERT_TRUE(rd.index.has_value());
    ASSERT_EQ(rd.index->not_applicable.size(), 1u);
    const json& na = rd.index->not_applicable[0];
    EXPECT_EQ(na["method"], "multi-model");
    EXPECT_EQ(na["load"], "compare_drifting");
    EXPECT_EQ(na["reason"], "works on discrete contexts; the continuous load schedule has none");
    EXPECT_FALSE(fs::exists(dir / "cells" / (na["id"].get<std::string>() + ".json")));
    bool in_grid = false;
    for (const json& g : rd.index->grid) {
      if (g["id"] == na["id"]) in_grid = g.value("not_applicable", std::string()) == na["reason"];
    }
    EXPECT_TRUE(in_grid);
    ASSERT_TRUE(rd.summary.has_value());
    EXPECT_EQ(rd.summary->failed, 0);
    EXPECT_EQ(rd.summary->total, 9);
    ASSERT_EQ(rd.summary->not_applicable.size(), 1u);
    EXPECT_EQ(rd.summary->not_applicable[0].labels.method, "multi-model");
    EXPECT_EQ(rd.summary->not_applicable[0].seeds, std::vector<std::uint64_t>{1});
    EXPECT_EQ(rd.summary_json["counts"]["not_applicable"], 1);
    EXPECT_EQ(rd.summary_json["counts"]["failed"], 0);
    EXPECT_EQ(rd.cells.size(), 9u);
  }

  // the costs of every cell
  const results::ResultDir rd = results::ReadResultDir(out / "run");
  std::set<std::string> seen;
  for (const results::CellFile& cell : rd.cells) {
    const std::string method = cell.doc.labels.method;
    SCOPED_TRACE(method + " on " + cell.doc.labels.load);
    seen.insert(method);
    const json& c = Costs(cell.doc);
    ASSERT_TRUE(c.is_object());
    const json& cpu = c["cpu"];
    EXPECT_GT(cpu["test_s"].get<double>(), 0.0);
    EXPECT_EQ(cpu["test_steps"], 8000);  // 2 periods of 4 s at 1 ms
    EXPECT_NEAR(cpu["test_per_step_us"].get<double>(), 1e6 * cpu["test_s"].get<double>() / 8000,
                1e-9);
    EXPECT_GT(cpu["training_s"].get<double>(), 0.0);
    EXPECT_EQ(c["labeled_data"]["periods"].get<double>() > 0, c["labeled"].get<bool>());
    if (method == "pd" || method == "oracle" || method == "lwpr") {
      EXPECT_EQ(c["labeled_data"]["periods"], 0.0);
      EXPECT_EQ(c["labeled_data"]["seconds"], 0.0);
      EXPECT_EQ(c["labeled_data"]["conditions"], 0);
      EXPECT_FALSE(c["labeled"].get<bool>());
    }
    if (method == "pd" || method == "oracle") {
      EXPECT_EQ(c["models"], 0);
      EXPECT_EQ(c["parameters"], 0);
      EXPECT_FALSE(c["online"].get<bool>());
      EXPECT_EQ(c["privileged"].get<bool>(), method == "oracle");
      // the two bounds say which they are (results/bounds.h reads these)
      EXPECT_EQ(c["feedback_only"].get<bool>(), method == "pd");
      EXPECT_EQ(c["privileged_by"].is_string(), method == "oracle");
    }
    // what is privileged is said whenever it is, and only then
    EXPECT_EQ(c["privileged_by"].is_string(), c["privileged"].get<bool>()) << method;
    if (method != "pd") {
      EXPECT_FALSE(c["feedback_only"].get<bool>()) << method;
    }
    if (method == "lwpr") {
      EXPECT_EQ(c["models"], 1);
      EXPECT_GT(c["parameters"].get<long>(), 0);
      EXPECT_TRUE(c["online"].get<bool>());
    }
    if (method == "multi-model") {
      // one labeled period under each of the three contexts
      EXPECT_EQ(c["labeled_data"]["periods"], 3.0);
      EXPECT_EQ(c["labeled_data"]["seconds"], 12.0);
      EXPECT_EQ(c["labeled_data"]["conditions"], 3);
      EXPECT_EQ(c["models"], 3);
      EXPECT_GT(c["parameters"].get<long>(), 0);
    }
    if (method == "augmented") {
      EXPECT_EQ(c["labeled_data"]["periods"], 2.0);
      EXPECT_EQ(c["labeled_data"]["conditions"], 2);
      EXPECT_EQ(c["models"], 2);
    }
  }
  EXPECT_EQ(seen, (std::set<std::string>{"pd", "oracle", "lwpr", "multi-model", "augmented"}));
  // the labeled phases cost CPU time the baselines do not spend: at least a microsecond for each
  // of their 12,000 control steps (three periods of 4 s)
  double pd_training = 0.0, mm_training = 0.0;
  for (const results::CellFile& cell : rd.cells) {
    const double t = Costs(cell.doc)["cpu"]["training_s"].get<double>();
    if (cell.doc.labels.method == "pd") pd_training = std::max(pd_training, t);
    if (cell.doc.labels.method == "multi-model") mm_training = t;
  }
  EXPECT_GT(mm_training - pd_training, 12000 * 1e-6);
  fs::remove_all(out);
}

}  // namespace
}  // namespace adb::methods
