// Tests for the EstimateRecorder of harness/recorders.cc through harness/episode.cc: continuous
// estimates of a plug-in method scored against the truth of the load schedule. The toy
// methods (toy_estimators.h) are registered here only; no harness file knows them.

#include <gtest/gtest.h>

#include <cmath>

#include "fixture.h"
#include "harness/episode.h"
#include "harness/episode_config.h"
#include "toy_estimators.h"

namespace adb::harness {
namespace {

using nlohmann::json;

MethodRegistry ToyRegistry() {
  MethodRegistry registry;
  test::RegisterToyEstimators(&registry);
  return registry;
}

CellSpec MakeCell(const MethodRegistry& registry, const std::string& method, const json& load,
                  std::uint64_t seed, const json& params = json::object()) {
  const json robot =
      ResolveRobotEntry({{"name", "arm3"}}, "", "robots[0]", ::adb::test::AssetsDir());
  CellSpec c;
  c.id = "test";
  c.config = {
      {"robot", robot},
      {"method",
       {{"name", method},
        {"params", registry.ValidateParams(*registry.Find(method), params, "", "")}}},
      {"load", ResolveLoadEntry(load, "", "loads[0]", ::adb::test::AssetsDir(), {robot})},
      {"noise", ResolveNoiseEntry(0, "", "noise[0]")},
      {"seed", seed},
      {"episode", ResolveEpisodeSettings({{"iterations", 4}, {"pd_iterations", 1}}, "", "ep")}};
  return c;
}

// piecewise-constant random loads, a new one every second
const json kSwitching = {{"type", "random_switch_continuous"},
                         {"link", -1},
                         {"mass", {0.5, 3.0}},
                         {"com_axis", "z"},
                         {"com", {0.0, 0.15}},
                         {"shape", {{"box", {0.1, 0.1, 0.1}}}},
                         {"switch_interval", 1.0},
                         {"switch_probability", 1.0}};

TEST(EstimateEpisodeTest, ExactEstimatesScoreZeroAndSettleAtOnce) {
  const MethodRegistry registry = ToyRegistry();
  const CellOutcome o = RunEpisode(MakeCell(registry, "exact_load", kSwitching, 3), registry);
  ASSERT_EQ(o.status, CellStatus::kOk) << o.error;
  const json& s = o.metrics["summary"];
  EXPECT_EQ(s["mass_nmse"].get<double>(), 0.0);
  // the mass varies, so does m cz: each parameter with a varying truth scores its own nMSE
  EXPECT_EQ(s["load_param_nmse.m"].get<double>(), 0.0);
  EXPECT_EQ(s["load_param_nmse.mcz"].get<double>(), 0.0);
  EXPECT_EQ(s["estimate_settling_time"].get<double>(), 0.0);
  // the series: estimate and truth per quantity at the series points, equal here
  const json& series = o.series["estimates"];
  ASSERT_TRUE(series.contains("mass"));
  EXPECT_EQ(series["mass"]["unit"], "kg");
  EXPECT_EQ(series["mass"]["estimate"], series["mass"]["truth"]);
  EXPECT_EQ(series["mass"]["estimate"].size(), o.series["t"].size());
  EXPECT_EQ(series["mass"]["truth"], o.series["payload_mass"]);
  const json& q = o.metrics["estimates"]["quantities"];
  ASSERT_EQ(q.size(), 11u);
  EXPECT_EQ(q[1]["param"], "m");
  EXPECT_EQ(q[1]["name"], "load." + q[1]["link"].get<std::string>() + ".m");
  EXPECT_GT(q[0]["settling"].size(), 0u) << "the schedule switched";
}

TEST(EstimateEpisodeTest, AConstantEstimateScoresItsClosedForm) {
  const MethodRegistry registry = ToyRegistry();
  const CellOutcome exact = RunEpisode(MakeCell(registry, "exact_load", kSwitching, 5), registry);
  const CellOutcome o =
      RunEpisode(MakeCell(registry, "constant_load", kSwitching, 5, {{"mass", 1.0}}), registry);
  ASSERT_EQ(o.status, CellStatus::kOk) << o.error;
  // the truth, at full rate, is in the exact method's series only at series points; the closed
  // form needs the full-rate values: 1 + (c - mean)^2 / var over the episode's steps
  const json& truth = exact.series["estimates"]["mass"]["truth"];
  double mean = 0.0, var = 0.0;
  for (const json& v : truth) mean += v.get<double>();
  mean /= static_cast<double>(truth.size());
  for (const json& v : truth) var += std::pow(v.get<double>() - mean, 2);
  var /= static_cast<double>(truth.size());
  const double expected = 1.0 + std::pow(1.0 - mean, 2) / var;
  // series points sample the piecewise-constant truth evenly: the full-rate value agrees
  EXPECT_NEAR(o.metrics["summary"]["mass_nmse"].get<double>(), expected, 0.02 * expected);
  EXPECT_GE(o.metrics["summary"]["mass_nmse"].get<double>(), 1.0);
  // a vector without truth is recorded, not scored
  EXPECT_TRUE(o.series["estimates"]["weights[0]"]["truth"].is_null());
  EXPECT_EQ(o.metrics["estimates"]["quantities"].size(), 2u);
  EXPECT_FALSE(o.metrics["summary"].contains("load_param_nmse.m"));
}

TEST(EstimateEpisodeTest, AStationaryLoadGivesTheAcrossTrialsComponents) {
  const MethodRegistry registry = ToyRegistry();
  const json load = {{"type", "random_static"}, {"link", -1},         {"mass", {0.5, 3.0}},
                     {"com_axis", "z"},         {"com", {0.0, 0.15}}, {"shape", "point"}};
  const CellOutcome o = RunEpisode(MakeCell(registry, "exact_load", load, 2), registry);
  ASSERT_EQ(o.status, CellStatus::kOk) << o.error;
  const json& s = o.metrics["summary"];
  EXPECT_TRUE(s["mass_nmse"].is_null()) << "a static mass has no variance to normalise by";
  EXPECT_EQ(s["load_param_nmse.m"].get<double>(), 0.0);
  const json& c = o.metrics["estimates"]["load_param_nmse.m"];
  EXPECT_EQ(c["sq_error"].get<double>(), 0.0);
  // the truth of m is the last link's mass plus the drawn payload's
  const double payload = o.series["payload_mass"][0].get<double>();
  EXPECT_GT(c["truth"].get<double>(), payload);
  EXPECT_GE(payload, 0.5);
  EXPECT_LE(payload, 3.0);
  EXPECT_TRUE(s["estimate_settling_time"].is_null()) << "no switch";
}

TEST(EstimateEpisodeTest, MethodsWithoutEstimatesWriteNothingNew) {
  const MethodRegistry registry = ToyRegistry();
  MethodRegistry plain;
  MethodInfo pd;
  pd.name = "toy_pd";
  pd.make = [](const MethodContext& ctx) -> std::unique_ptr<Method> {
    struct Pd : Method {
      explicit Pd(const MethodContext& c) : ctx(c) {}
      void Control(const ControlInput& in, ControlOutput* out) override {
        test::ToyPd(ctx, in, out);
      }
      bool Observe(const Sample&, bool, Eigen::Ref<Eigen::VectorXd>) override { return false; }
      MethodContext ctx;
    };
    return std::make_unique<Pd>(ctx);
  };
  plain.Register(pd);
  const CellOutcome o = RunEpisode(MakeCell(plain, "toy_pd", kSwitching, 1), plain);
  ASSERT_EQ(o.status, CellStatus::kOk) << o.error;
  EXPECT_FALSE(o.series.contains("estimates"));
  EXPECT_FALSE(o.metrics.contains("estimates"));
  EXPECT_FALSE(o.metrics["summary"].contains("mass_nmse"));
}

}  // namespace
}  // namespace adb::harness
