// Tests for learn/learn_command.cc.

#include "learn/learn_command.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/build_info.h"
#include "common/config_error.h"
#include "learn/lwpr.h"
#include "learn/spgp.h"
#include "learn/synthetic.h"

namespace adb::learn {
namespace {

namespace fs = std::filesystem;

std::string TestData(const std::string& name) {
  return std::string(build::SourceDir()) + "/tests/testdata/learn/" + name;
}

class LearnCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("adb_learn_cmd_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // writes `d` as CSV (inputs then outputs), with a header line if asked
  std::string WriteCsv(const std::string& name, const Dataset& d, bool header) {
    const fs::path p = dir_ / name;
    std::ofstream out(p);
    if (header) out << "x1,x2,y\n";
    out.precision(17);
    for (long i = 0; i < d.size(); ++i) {
      out << d.x(0, i) << "," << d.x(1, i) << "," << d.y(0, i) << "\n";
    }
    return p.string();
  }

  // runs the command, returning its stdout parsed as JSON
  nlohmann::json Run(const std::vector<std::string>& args, int* rc) {
    ::testing::internal::CaptureStdout();
    *rc = RunLearnCommand(args);
    return nlohmann::json::parse(::testing::internal::GetCapturedStdout());
  }

  // the ConfigError message of running the command with `args`
  std::string ErrorOf(const std::vector<std::string>& args) {
    try {
      RunLearnCommand(args);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  }

  fs::path dir_;
};

TEST_F(LearnCommandTest, TrainsAndReportsTheCrossFunction) {
  const std::string train = WriteCsv("train.csv", MakeCrossData(500, 0.1, 1), true);
  const std::string test = WriteCsv("test.csv", MakeCrossGrid(), false);
  const fs::path cfg = dir_ / "lwpr.json";
  std::ofstream(cfg) << R"({"init_D": [[25, 0], [0, 25]], "init_alpha": 250, "w_gen": 0.2,
                           "diag_only": false, "meta": true, "meta_rate": 250,
                           "norm_in": 1, "norm_out": 1})";
  const std::string model = (dir_ / "model.json").string();
  int rc = -1;
  const nlohmann::json out = Run({"--train", train, "--test", test, "--inputs", "2", "--config",
                                  cfg.string(), "--epochs", "20", "--seed", "1", "--save", model},
                                 &rc);
  EXPECT_EQ(rc, 0);
  ASSERT_EQ(out["nmse"].size(), 1u);
  EXPECT_LE(out["nmse"][0].get<double>(), 0.06);
  EXPECT_GT(out["fields"][0].get<int>(), 10);
  EXPECT_EQ(out["updates"].get<long>(), 20 * 500);
  EXPECT_GT(out["wall_s"].get<double>(), 0.0);
  EXPECT_GT(out["us_per_update"].get<double>(), 0.0);
  EXPECT_GT(out["us_per_predict"].get<double>(), 0.0);
  EXPECT_EQ(out["n_test"].get<long>(), 41 * 41);
  // the saved model predicts what the command measured
  const LwprModel m = LoadLwprModel(model);
  EXPECT_EQ(m.n_rf(0), out["fields"][0].get<int>());
  // the same seed gives the same result
  int rc2 = -1;
  const nlohmann::json again = Run({"--train", train, "--test", test, "--inputs", "2", "--config",
                                    cfg.string(), "--epochs", "20", "--seed", "1"},
                                   &rc2);
  EXPECT_EQ(again["nmse"], out["nmse"]);
  EXPECT_EQ(again["fields"], out["fields"]);
}

TEST_F(LearnCommandTest, NormalisesFromTheTrainingDataByDefault) {
  const std::string train = WriteCsv("train.csv", MakeCrossData(300, 0.1, 2), false);
  int rc = -1;
  const nlohmann::json out = Run({"--train", train, "--test", train, "--inputs", "2"}, &rc);
  EXPECT_EQ(rc, 0);
  EXPECT_EQ(out["updates"].get<long>(), 300);
  EXPECT_LT(out["nmse"][0].get<double>(), 1.0);
}

TEST_F(LearnCommandTest, BadCsvNamesLineAndColumn) {
  const std::string good = WriteCsv("good.csv", MakeCrossData(20, 0.1, 3), false);
  std::string e = ErrorOf({"--train", TestData("ragged.csv"), "--test", good, "--inputs", "2"});
  EXPECT_NE(e.find("ragged.csv: line 3: has 2 columns, expected 3"), std::string::npos) << e;
  e = ErrorOf({"--train", TestData("nonnumeric.csv"), "--test", good, "--inputs", "2"});
  EXPECT_NE(e.find("nonnumeric.csv: line 2, column 2: not a finite number: 'abc'"),
            std::string::npos)
      << e;
  e = ErrorOf({"--train", TestData("nan_cell.csv"), "--test", good, "--inputs", "2"});
  EXPECT_NE(e.find("nan_cell.csv: line 2, column 2"), std::string::npos) << e;
  e = ErrorOf({"--train", TestData("two_columns.csv"), "--test", good, "--inputs", "2"});
  EXPECT_NE(e.find("needs at least 3"), std::string::npos) << e;
  // the test file must have the training file's columns
  e = ErrorOf({"--train", good, "--test", TestData("two_columns.csv"), "--inputs", "2"});
  EXPECT_NE(e.find("two_columns.csv: line 1: has 2 columns, expected 3"), std::string::npos) << e;
  e = ErrorOf({"--train", (dir_ / "missing.csv").string(), "--test", good, "--inputs", "2"});
  EXPECT_NE(e.find("no such file"), std::string::npos) << e;
}

TEST_F(LearnCommandTest, BadFlagsAndConfigAreConfigErrors) {
  const std::string good = WriteCsv("good.csv", MakeCrossData(20, 0.1, 4), false);
  EXPECT_NE(ErrorOf({"--train", good, "--inputs", "2"}).find("--test: is required"),
            std::string::npos);
  EXPECT_NE(ErrorOf({"--train", good, "--test", good}).find("--inputs: is required"),
            std::string::npos);
  EXPECT_NE(ErrorOf({"--train", good, "--test", good, "--inputs", "two"})
                .find("--inputs: must be an integer"),
            std::string::npos);
  EXPECT_NE(
      ErrorOf({"--train", good, "--test", good, "--inputs", "2", "--epochs", "0"}).find("--epochs"),
      std::string::npos);
  EXPECT_NE(ErrorOf({"--train", good, "--test", good, "--inputs", "2", "--bogus", "1"})
                .find("--bogus: unknown flag"),
            std::string::npos);
  EXPECT_NE(ErrorOf({"--train", good, "--test", good, "--inputs"}).find("--inputs: needs a value"),
            std::string::npos);
  const std::string e = ErrorOf(
      {"--train", good, "--test", good, "--inputs", "2", "--config", TestData("bad_config.json")});
  EXPECT_NE(e.find("bad_config.json: wgen: unknown key"), std::string::npos) << e;
}

// Bad input that the command once took: each a clear error before any training
TEST_F(LearnCommandTest, RefusesInputWhoseResultWouldBeMeaningless) {
  const std::string good = WriteCsv("good.csv", MakeCrossData(20, 0.1, 6), false);
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream((dir_ / name).string()) << text;
    return (dir_ / name).string();
  };
  // a one-row or constant-output test file has no nMSE
  std::string e =
      ErrorOf({"--train", good, "--test", write("one.csv", "0.1,0.2,0.3\n"), "--inputs", "2"});
  EXPECT_NE(e.find("one.csv: has 1 data row"), std::string::npos) << e;
  e = ErrorOf({"--train", good, "--test", write("flat.csv", "0.1,0.2,1\n0.3,0.4,1\n0.5,0.1,1\n"),
               "--inputs", "2"});
  EXPECT_NE(e.find("flat.csv: column 3: output 1 is constant"), std::string::npos) << e;
  // a value whose square overflows, and hexadecimal
  e = ErrorOf(
      {"--train", write("huge.csv", "0.1,0.2,1\n0.3,1e308,2\n"), "--test", good, "--inputs", "2"});
  EXPECT_NE(e.find("huge.csv: line 2, column 2: '1e308' is beyond +-1e150"), std::string::npos)
      << e;
  e = ErrorOf(
      {"--train", write("hex.csv", "0.1,0.2,1\n0.3,0x10,2\n"), "--test", good, "--inputs", "2"});
  EXPECT_NE(e.find("hex.csv: line 2, column 2: not a finite number: '0x10'"), std::string::npos)
      << e;
  // --save: empty, or into a directory that is not there (checked before training)
  e = ErrorOf({"--train", good, "--test", good, "--inputs", "2", "--save", ""});
  EXPECT_NE(e.find("--save: must be a file name"), std::string::npos) << e;
  const std::string nowhere = (dir_ / "no" / "such" / "model.json").string();
  e = ErrorOf({"--train", good, "--test", good, "--inputs", "2", "--save", nowhere});
  EXPECT_NE(e.find("--save: no directory"), std::string::npos) << e;
  // a flag given twice
  e = ErrorOf({"--train", good, "--test", good, "--inputs", "2", "--inputs", "1"});
  EXPECT_NE(e.find("--inputs: given more than once"), std::string::npos) << e;
}

TEST_F(LearnCommandTest, TrainsSpgpAndReportsItsFields) {
  const std::string train = WriteCsv("train.csv", MakeCrossData(200, 0.1, 5), true);
  const std::string test = WriteCsv("test.csv", MakeCrossGrid(), false);
  const fs::path cfg = dir_ / "spgp.json";
  std::ofstream(cfg) << R"({"pseudo_inputs": 15, "iterations": 40, "init": "kmeans"})";
  const std::string model = (dir_ / "model.json").string();
  const std::vector<std::string> args = {"--train",  train,        "--test",    test,
                                         "--inputs", "2",          "--learner", "spgp",
                                         "--config", cfg.string(), "--seed",    "3"};
  std::vector<std::string> with_save = args;
  with_save.insert(with_save.end(), {"--save", model});
  int rc = -1;
  const nlohmann::json out = Run(with_save, &rc);
  EXPECT_EQ(rc, 0);
  EXPECT_EQ(out["learner"], "spgp");
  ASSERT_EQ(out["nmse"].size(), 1u);
  // 200 noisy samples do not resolve the cross's thin ridges (measured 0.18)
  EXPECT_LT(out["nmse"][0].get<double>(), 0.3);
  ASSERT_EQ(out["log_marginal_likelihood"].size(), 1u);
  EXPECT_TRUE(std::isfinite(out["log_marginal_likelihood"][0].get<double>()));
  EXPECT_GT(out["iterations"][0].get<int>(), 0);
  EXPECT_EQ(out["stop"].size(), 1u);
  EXPECT_GT(out["train_s"].get<double>(), 0.0);
  EXPECT_GE(out["wall_s"].get<double>(), out["train_s"].get<double>());
  EXPECT_GT(out["us_per_predict"].get<double>(), 0.0);
  EXPECT_GT(out["us_per_predict_stddev"].get<double>(), 0.0);
  EXPECT_GT(out["mean_stddev"].get<double>(), 0.0);
  EXPECT_EQ(out["n_pseudo"].get<int>(), 15);
  EXPECT_EQ(out["n_train"].get<long>(), 200);
  EXPECT_EQ(out["n_test"].get<long>(), 41 * 41);
  EXPECT_EQ(out["n_in"].get<int>(), 2);
  EXPECT_EQ(out["n_out"].get<int>(), 1);
  // the configuration used, with --seed in it
  EXPECT_EQ(out["config"]["pseudo_inputs"].get<int>(), 15);
  EXPECT_EQ(out["config"]["init"], "kmeans");
  EXPECT_EQ(out["config"]["seed"].get<int>(), 3);
  EXPECT_FALSE(out.contains("fields"));
  // the saved model is the one measured
  const SpgpModel m = LoadSpgpModel(model);
  EXPECT_EQ(m.n_pseudo(), 15);
  EXPECT_EQ(m.out[0].fit.log_marginal_likelihood, out["log_marginal_likelihood"][0].get<double>());
  // the same seed gives the same result
  int rc2 = -1;
  const nlohmann::json again = Run(args, &rc2);
  EXPECT_EQ(again["nmse"], out["nmse"]);
  EXPECT_EQ(again["log_marginal_likelihood"], out["log_marginal_likelihood"]);
}

TEST_F(LearnCommandTest, SpgpConfigKeysDefault) {
  // only "iterations" set (kept small): M is the default 100, the seed the default 0
  const std::string train = WriteCsv("train.csv", MakeCrossData(110, 0.1, 6), false);
  const fs::path cfg = dir_ / "spgp.json";
  std::ofstream(cfg) << R"({"iterations": 3})";
  int rc = -1;
  const nlohmann::json out = Run({"--train", train, "--test", train, "--inputs", "2",
                                  "--learner=spgp", "--config", cfg.string()},
                                 &rc);
  EXPECT_EQ(rc, 0);
  EXPECT_EQ(out["config"]["pseudo_inputs"].get<int>(), 100);
  EXPECT_EQ(out["config"]["seed"].get<int>(), 0);
  EXPECT_EQ(out["config"]["jitter"].get<double>(), 1e-6);
  EXPECT_LE(out["iterations"][0].get<int>(), 3);
  EXPECT_LT(out["nmse"][0].get<double>(), 1.0);
}

TEST_F(LearnCommandTest, BadLearnerAndSpgpFlagsAreConfigErrors) {
  const std::string good = WriteCsv("good.csv", MakeCrossData(20, 0.1, 7), false);
  const std::vector<std::string> base = {"--train", good, "--test", good, "--inputs", "2"};
  const auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = base;
    a.insert(a.end(), extra.begin(), extra.end());
    return ErrorOf(a);
  };
  std::string e = with({"--learner", "gp"});
  EXPECT_NE(e.find("--learner: must be lwpr or spgp, got 'gp'"), std::string::npos) << e;
  e = with({"--learner", "spgp", "--epochs", "2"});
  EXPECT_NE(e.find("--epochs: does not apply to --learner spgp"), std::string::npos) << e;
  const fs::path bad = dir_ / "spgp.json";
  std::ofstream(bad) << R"({"pseudo_input": 5})";
  e = with({"--learner", "spgp", "--config", bad.string()});
  EXPECT_NE(e.find("spgp.json: pseudo_input: unknown key"), std::string::npos) << e;
  // the default M = 100 needs at least 100 training rows
  e = with({"--learner", "spgp"});
  EXPECT_NE(e.find("pseudo_inputs: is 100 but there are only 20 training samples"),
            std::string::npos)
      << e;
}

TEST_F(LearnCommandTest, HelpPrintsUsage) {
  ::testing::internal::CaptureStdout();
  EXPECT_EQ(RunLearnCommand(std::vector<std::string>{"--help"}), 0);
  const std::string usage = ::testing::internal::GetCapturedStdout();
  EXPECT_NE(usage.find("usage: adaptbench learn"), std::string::npos);
  EXPECT_NE(usage.find("[--learner lwpr|spgp]"), std::string::npos);
}

}  // namespace
}  // namespace adb::learn
