// The augmented model with Kalman estimation of the payload's mass (paper 000 §IV,
// methods/augmented_method.cc) through real episodes, and its parameter checks.

#include <gtest/gtest.h>

#include "common/config_error.h"
#include "fixture.h"
#include "harness/episode.h"
#include "harness/episode_config.h"
#include "harness/sweep_config.h"
#include "methods/builtin.h"
#include "sweep_errors.h"

namespace adb {
namespace {

using nlohmann::json;

harness::CellSpec AugmentedCell(json params, const json& load, double noise, const json& episode) {
  const json robot =
      harness::ResolveRobotEntry(json{{"name", "arm3"}}, "", "robots[0]", test::AssetsDir());
  const harness::MethodRegistry& reg = methods::BuiltinMethods();
  json validated = reg.ValidateParams(*reg.Find("augmented"), params, "", "methods[0]");
  for (json& c : validated["contexts"]) {
    c = harness::ResolvePayloadEntry(c, "", "contexts", test::AssetsDir(), {robot});
  }
  harness::CellSpec cell;
  cell.id = "test";
  cell.config = {
      {"robot", robot},
      {"method", {{"name", "augmented"}, {"params", validated}}},
      {"load", harness::ResolveLoadEntry(load, "", "loads[0]", test::AssetsDir(), {robot})},
      {"noise", harness::ResolveNoiseEntry(noise, "", "noise[0]")},
      {"seed", 1},
      {"episode", harness::ResolveEpisodeSettings(episode, "", "episode")}};
  return cell;
}

const json kContexts = {"sphere_0.75kg", "sphere_2.25kg"};

// with the arm's true dynamics at the two labeled masses and no sensor noise, the filtered
// mass of a static payload of the same shape converges to its true mass (interpolated and
// extrapolated), under pure feedback and with the estimate in the feed-forward
TEST(AugmentedTest, TrueModelsFindTheMassOfAStaticLoad) {
  const json ep = {{"iterations", 2}, {"pd_iterations", 1}, {"series_points", 200}};
  for (const char* control : {"feedback", "augmented"}) {
    for (const auto& [payload, mass] : std::vector<std::pair<std::string, double>>{
             {"sphere_1.75kg", 1.75}, {"sphere_3.25kg", 3.25}}) {
      const harness::CellOutcome o = harness::RunEpisode(
          AugmentedCell({{"models", "true"}, {"contexts", kContexts}, {"control", control}},
                        json{{"type", "static"}, {"payload", payload}}, 0.0, ep),
          methods::BuiltinMethods());
      ASSERT_EQ(o.status, harness::CellStatus::kOk) << o.error;
      const json& m = o.series["estimates"]["mass"];
      ASSERT_FALSE(m.is_null());
      EXPECT_NEAR(m["estimate"].back().get<double>(), mass, 1e-3 * mass)
          << control << " " << payload;
      EXPECT_DOUBLE_EQ(m["truth"].back().get<double>(), mass);
    }
  }
}

// the log-mass filter finds the masses, interpolated and extrapolated (0.25 kg, below both
// labeled masses, among them), and every one of its estimates is a positive mass
TEST(AugmentedTest, TheLogMassFilterFindsTheMassAndStaysPositive) {
  const json ep = {{"iterations", 2}, {"pd_iterations", 1}, {"series_points", 200}};
  for (const auto& [payload, mass] : std::vector<std::pair<std::string, double>>{
           {"sphere_0.25kg", 0.25}, {"sphere_1.75kg", 1.75}, {"sphere_3.25kg", 3.25}}) {
    const harness::CellOutcome o = harness::RunEpisode(
        AugmentedCell({{"models", "true"}, {"contexts", kContexts}, {"mass", "log"}},
                      json{{"type", "static"}, {"payload", payload}}, 0.0, ep),
        methods::BuiltinMethods());
    ASSERT_EQ(o.status, harness::CellStatus::kOk) << o.error;
    const json& m = o.series["estimates"]["mass"];
    ASSERT_FALSE(m.is_null());
    EXPECT_NEAR(m["estimate"].back().get<double>(), mass, 1e-3 * mass) << payload;
    for (const json& v : m["estimate"]) EXPECT_GT(v.get<double>(), 0.0) << payload;
  }
}

// a mass step: the filter follows with the lag its random walk implies (a larger transition
// noise follows faster), and the smoothed estimate is offered offline
TEST(AugmentedTest, AMassStepIsFollowedFasterWithMoreTransitionNoise) {
  const json ep = {{"iterations", 2}, {"pd_iterations", 0}, {"series_points", 800}};
  const json load = {
      {"type", "sudden"}, {"before", "sphere_0.75kg"}, {"after", "sphere_2.25kg"}, {"time", 2.0}};
  auto error_after = [&](double transition_std, double dt_after) {
    const harness::CellOutcome o =
        harness::RunEpisode(AugmentedCell({{"models", "true"},
                                           {"contexts", kContexts},
                                           {"control", "feedback"},
                                           {"transition_std", transition_std}},
                                          load, 0.0, ep),
                            methods::BuiltinMethods());
    EXPECT_EQ(o.status, harness::CellStatus::kOk) << o.error;
    const json& t = o.series["t"];
    const json& m = o.series["estimates"]["mass"];
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (t[i].get<double>() >= 2.0 + dt_after) {
        return std::abs(m["estimate"][i].get<double>() - 2.25);
      }
    }
    return 1e9;
  };
  const double slow = error_after(1e-4, 0.05), fast = error_after(1e-2, 0.05);
  EXPECT_LT(fast, 0.5 * slow) << "fast " << fast << " slow " << slow;
  EXPECT_LT(error_after(1e-2, 1.0), 0.01);
}

// `context: true` evaluates the model at the payload's true mass: with the true dynamics at
// two labeled masses the augmented model is exact for any mass of the shape (the dynamics are
// linear in it), so its torque prediction beats the same model at an estimate held far off by a
// tight prior
TEST(AugmentedTest, TheTrueContextMeasuresTheModelAlone) {
  const json ep = {{"iterations", 2}, {"pd_iterations", 1}};
  const json load = {{"type", "static"}, {"payload", "sphere_3.25kg"}};
  auto nmse = [&](const char* context) {
    const harness::CellOutcome o = harness::RunEpisode(AugmentedCell({{"models", "true"},
                                                                      {"contexts", kContexts},
                                                                      {"control", "feedback"},
                                                                      {"temporal", "none"},
                                                                      {"prior_std", 1e-3},
                                                                      {"context", context}},
                                                                     load, 0.0, ep),
                                                       methods::BuiltinMethods());
    EXPECT_EQ(o.status, harness::CellStatus::kOk) << o.error;
    return o.metrics.at("summary").at("nmse").get<double>();
  };
  const double exact = nmse("true"), estimated = nmse("estimated");
  EXPECT_LT(exact, 1e-6);
  EXPECT_GT(estimated, 100.0 * exact) << "exact " << exact;
}

TEST(AugmentedTest, BadParametersNameTheSweepEntry) {
  auto expect_error = [](const json& params, const std::string& path, const std::string& text) {
    test::ExpectMethodEntryError("augmented", params, "static_1kg", path, text);
  };
  expect_error({{"transition_std", -0.1}}, "methods[0].params.transition_std", "must be in");
  expect_error({{"context", "guessed"}}, "methods[0].params.context",
               "must be \"estimated\" or \"true\"");
  expect_error({{"contexts", {"sphere_0.75kg"}}}, "methods[0].params.contexts",
               "at least 2 payloads");
  expect_error({{"contexts", {"sphere_0.75kg", "point_1kg"}}}, "methods[0].params",
               "is not the shape of contexts[0]");
  expect_error({{"contexts",
                 {"sphere_0.75kg",
                  {{"name", "same"},
                   {"mass", 0.75},
                   {"com", {0.05, 0, 0}},
                   {"inertia", {{"box", {0.1, 0.1, 0.1}}}}}}}},
               "methods[0].params", "is not the shape");
  // two labeled contexts of the same mass and shape are the same payload
  expect_error({{"contexts",
                 {"sphere_0.75kg",
                  {{"name", "again"},
                   {"mass", 0.75},
                   {"com", {0.05, 0, 0}},
                   {"inertia", {{"sphere", 0.04}}}}}}},
               "methods[0].params.contexts[1]", "the same payload as");
  // more PD periods than the training phase has, and more periods than memory holds
  expect_error({{"training_pd_iterations", 100}, {"training_iterations", 1}},
               "methods[0].params.training_pd_iterations",
               "100 periods of PD are more than the training phase's 1");
  expect_error({{"training_iterations", 2147483647}}, "methods[0].params.training_iterations",
               "control steps");
}

// the documented defaults (paper 000's two spheres) are a valid entry
TEST(AugmentedTest, TheDefaultsAreValid) {
  const json doc = {
      {"name", "x"},  {"robots", {"arm3"}}, {"methods", {"augmented"}}, {"loads", {"static_1kg"}},
      {"noise", {0}}, {"seeds", {1u}}};
  const harness::Sweep sweep = harness::ParseSweep(
      doc, "sweep.json", methods::BuiltinMethods(),
      harness::BuiltinSweepResolvers(methods::BuiltinMethods()), test::AssetsDir());
  ASSERT_EQ(sweep.cells.size(), 1u);
  const json contexts = sweep.cells[0].spec.config.at("method").at("params").at("contexts");
  ASSERT_EQ(contexts.size(), 2u);
  EXPECT_EQ(contexts[0].at("name"), "sphere_0.75kg");
  EXPECT_EQ(contexts[1].at("name"), "sphere_2.25kg");
}

}  // namespace
}  // namespace adb
