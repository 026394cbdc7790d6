// Tests for learn/lwpr_config.cc.

#include "learn/lwpr_config.h"

#include <gtest/gtest.h>

#include <string>

#include "common/config_error.h"

namespace adb::learn {
namespace {

using nlohmann::json;

// the message of the ConfigError that parsing `text` throws, or "" if it parses
std::string ErrorOf(const std::string& text, int n_in = 2, int n_out = 1) {
  try {
    ParseLwprConfig(json::parse(text), n_in, n_out, "lwpr.json", "lwpr");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(LwprConfigTest, DefaultsAreTheReferenceLibrarys) {
  const LwprConfig c = ParseLwprConfig(json::object(), 3, 2);
  EXPECT_EQ(c.init_D, 25.0 * Eigen::MatrixXd::Identity(3, 3));
  EXPECT_EQ(c.init_alpha, Eigen::MatrixXd::Constant(3, 3, 50.0));
  EXPECT_EQ(c.w_gen, 0.1);
  EXPECT_EQ(c.w_prune, 1.0);
  EXPECT_EQ(c.penalty, 1e-6);
  EXPECT_EQ(c.init_lambda, 0.999);
  EXPECT_EQ(c.final_lambda, 0.99999);
  EXPECT_EQ(c.tau_lambda, 0.9999);
  EXPECT_EQ(c.add_threshold, 0.5);
  EXPECT_TRUE(c.diag_only);
  EXPECT_FALSE(c.meta);
  EXPECT_EQ(c.norm_in, Eigen::VectorXd::Ones(3));
  EXPECT_EQ(c.norm_out, Eigen::VectorXd::Ones(2));
}

TEST(LwprConfigTest, InitDAsScalarVectorOrMatrix) {
  EXPECT_EQ(ParseLwprConfig(json::parse(R"({"init_D": 50})"), 2, 1).init_D,
            50.0 * Eigen::MatrixXd::Identity(2, 2));
  const LwprConfig v = ParseLwprConfig(json::parse(R"({"init_D": [10, 20]})"), 2, 1);
  EXPECT_EQ(v.init_D(0, 0), 10.0);
  EXPECT_EQ(v.init_D(1, 1), 20.0);
  EXPECT_EQ(v.init_D(0, 1), 0.0);
  const LwprConfig m =
      ParseLwprConfig(json::parse(R"({"init_D": [[10, 2], [2, 20]], "diag_only": false})"), 2, 1);
  EXPECT_EQ(m.init_D(0, 1), 2.0);
  EXPECT_EQ(m.init_D(1, 0), 2.0);
}

TEST(LwprConfigTest, ParsesEveryKeyAndRoundTrips) {
  const std::string text = R"({"init_D": 0.05, "init_alpha": 250, "w_gen": 0.2, "w_prune": 0.9,
    "diag_only": true, "meta": true, "meta_rate": 100, "penalty": 1e-5, "update_D": false,
    "init_lambda": 0.99, "final_lambda": 0.9999, "tau_lambda": 0.99, "add_threshold": 0.7,
    "n_reg": 3, "max_reg": 5, "norm_in": [1, 2, 3, 4, 5, 6], "norm_out": 2, "kernel": "BiSquare",
    "init_S2": 1e-8, "w_cutoff": 0.01, "max_fields": 50, "scan_bound": false,
    "nonfinite": "skip"})";
  const LwprConfig c = ParseLwprConfig(json::parse(text), 6, 1);
  EXPECT_EQ(c.init_D, 0.05 * Eigen::MatrixXd::Identity(6, 6));
  EXPECT_EQ(c.w_prune, 0.9);
  EXPECT_EQ(c.kernel, LwprKernel::kBiSquare);
  EXPECT_EQ(c.n_reg, 3);
  EXPECT_EQ(c.effective_max_reg(), 5);
  EXPECT_EQ(c.norm_in(5), 6.0);
  EXPECT_EQ(c.norm_out(0), 2.0);
  EXPECT_EQ(c.nonfinite, LwprNonFinite::kSkip);
  EXPECT_FALSE(c.scan_bound);
  // the JSON form reads back to the same configuration
  const json j = LwprConfigToJson(c);
  EXPECT_EQ(LwprConfigToJson(ParseLwprConfig(j, 6, 1)).dump(), j.dump());
}

TEST(LwprConfigTest, UnknownKeyNamesItsPath) {
  const std::string e = ErrorOf(R"({"w_gen": 0.2, "wgen": 0.3})");
  EXPECT_NE(e.find("lwpr.json: lwpr.wgen: unknown key"), std::string::npos) << e;
}

TEST(LwprConfigTest, InvalidValuesNameTheField) {
  EXPECT_NE(ErrorOf(R"({"w_gen": 1.5})").find("lwpr.w_gen: must be in (0, 1), got 1.5"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"w_gen": 0})").find("lwpr.w_gen"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({"w_gen": "big"})").find("lwpr.w_gen: must be a number"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({"w_prune": 0.05})").find("lwpr.w_prune"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({"init_D": -1})").find("lwpr.init_D: must be positive definite"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"init_D": [[1, 2], [2, 1]], "diag_only": false})")
                .find("lwpr.init_D: must be positive definite"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"init_D": [[1, 0.5], [0, 1]], "diag_only": false})")
                .find("lwpr.init_D: must be symmetric"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"init_D": [[2, 0.5], [0.5, 2]]})").find("must be diagonal"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"init_D": [1, 2, 3]})").find("lwpr.init_D: must have 2 entries (n_in)"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"init_D": [[1, 0, 0], [0, 1, 0]]})").find("lwpr.init_D[0]"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"norm_in": [1, 2, 3]})").find("lwpr.norm_in"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({"norm_out": 0})").find("lwpr.norm_out"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({"init_alpha": 0})").find("lwpr.init_alpha"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({"init_lambda": 1.5})").find("lwpr.init_lambda"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({"tau_lambda": -0.1})").find("lwpr.tau_lambda"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({"n_reg": 0})").find("lwpr.n_reg"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({"n_reg": 1.5})").find("lwpr.n_reg: must be an integer"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({"max_reg": 3})").find("lwpr.max_reg"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({"max_fields": 0})").find("lwpr.max_fields"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({"w_cutoff": 0.5})").find("lwpr.w_cutoff"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({"kernel": "Cauchy"})").find("lwpr.kernel"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({"nonfinite": "ignore"})").find("lwpr.nonfinite"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({"diag_only": 1})").find("lwpr.diag_only: must be true or false"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"n_in": 3})").find("lwpr.n_in: does not match"), std::string::npos);
  EXPECT_NE(ErrorOf(R"([1, 2])").find("must be a JSON object"), std::string::npos);
  EXPECT_EQ(ErrorOf(R"({"w_gen": 0.2, "init_D": [3, 4]})"), "");
}

}  // namespace
}  // namespace adb::learn
