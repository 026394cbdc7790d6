// The parametric inverse-dynamics model (paper 002, methods/pidm_method.cc) through real
// episodes with the arm's true dynamics in place of the sparse GPs, and its parameter checks.

#include <gtest/gtest.h>

#include "common/config_error.h"
#include "fixture.h"
#include "harness/episode.h"
#include "harness/episode_config.h"
#include "harness/sweep_config.h"
#include "learn/alloc_counter.h"  // tests/learn
#include "methods/builtin.h"
#include "sweep_errors.h"

namespace adb {
namespace {

using nlohmann::json;

harness::CellSpec Cell(const std::string& method, json params, const json& load,
                       const json& episode) {
  const json robot =
      harness::ResolveRobotEntry(json{{"name", "arm3"}}, "", "robots[0]", test::AssetsDir());
  const harness::MethodRegistry& reg = methods::BuiltinMethods();
  json validated = reg.ValidateParams(*reg.Find(method), params, "", "methods[0]");
  if (validated.contains("conditions")) {
    for (json& c : validated["conditions"]) {
      c = harness::ResolvePayloadEntry(c, "", "conditions", test::AssetsDir(), {robot});
    }
  }
  harness::CellSpec cell;
  cell.id = "test";
  cell.config = {
      {"robot", robot},
      {"method", {{"name", method}, {"params", validated}}},
      {"load", harness::ResolveLoadEntry(load, "", "loads[0]", test::AssetsDir(), {robot})},
      {"noise", harness::ResolveNoiseEntry(0.0, "", "noise[0]")},
      {"seed", 1},
      {"episode", harness::ResolveEpisodeSettings(episode, "", "episode")}};
  return cell;
}

double LastIteration(const harness::CellOutcome& o, const char* metric) {
  const json& it = o.metrics.at("per_iteration");
  double sum = 0.0;
  for (const json& v : it.back().at(metric)) sum += v.get<double>();
  return sum;
}

// The sphere's dynamics are affine in its mass, so a 1.25 kg sphere is inside the span of the
// conditions none, 0.75 kg and 2.25 kg: with the true dynamics as eigen-models the aligned
// torques have rank 2, the weights' RLS from zero recovers the test condition's weights (its
// mass's affine combination of the conditions'), and computed-torque tracking converges to the
// oracle's under the same law.
TEST(PidmTest, TrueEigenModelsRecoverAConditionInTheirSpan) {
  const json ep = {{"iterations", 3}, {"pd_iterations", 0}, {"series_points", 100}};
  const json load = {{"type", "static"}, {"payload", "sphere_1.25kg"}};
  const harness::CellOutcome o =
      harness::RunEpisode(Cell("pidm",
                               {{"models", "true"},
                                {"conditions", {"none", "sphere_0.75kg", "sphere_2.25kg"}},
                                {"explained", 1.0}},
                               load, ep),
                          methods::BuiltinMethods());
  ASSERT_EQ(o.status, harness::CellStatus::kOk) << o.error;
  const json& d = o.metrics.at("method");
  ASSERT_EQ(d.at("dimensions").get<int>(), 2) << d.dump();
  // the test condition's weights: (1 - 1.25 / 2.25) of none's and 1.25 / 2.25 of 2.25 kg's
  const json& w = d.at("condition_weights");
  const double b = 1.25 / 2.25;
  for (int j = 0; j < 2; ++j) {
    const double want = (1.0 - b) * w[0][j].get<double>() + b * w[2][j].get<double>();
    const json& got = o.series.at("estimates").at("weights[" + std::to_string(j) + "]");
    EXPECT_NEAR(got.at("estimate").back().get<double>(), want, 1e-3 * std::abs(want) + 1e-6)
        << "weight " << j;
  }
  EXPECT_LT(o.metrics.at("summary").at("nmse").get<double>(), 1e-3);

  const harness::CellOutcome oracle = harness::RunEpisode(
      Cell("oracle", {{"controller", "computed_torque"}}, load, ep), methods::BuiltinMethods());
  ASSERT_EQ(oracle.status, harness::CellStatus::kOk) << oracle.error;
  const harness::CellOutcome pd =
      harness::RunEpisode(Cell("pd", json::object(), load, ep), methods::BuiltinMethods());
  const double pidm_err = LastIteration(o, "tracking_error");
  const double oracle_err = LastIteration(oracle, "tracking_error");
  const double pd_err = LastIteration(pd, "tracking_error");
  EXPECT_LT(pidm_err, 1.5 * oracle_err + 1e-9) << "oracle " << oracle_err;
  EXPECT_LT(pidm_err, 0.01 * pd_err) << "pd " << pd_err;
}

// Control and Observe allocate nothing per step once trained, with the true eigen-models and
// with learned ones (a small SPGP), under computed torque and composite control
TEST(PidmTest, ControlStepsDoNotAllocate) {
  if (!test::AllocationsAreCounted()) GTEST_SKIP() << "allocations are not counted here";
  const json ep = {{"iterations", 1}, {"pd_iterations", 0}};
  const json conditions = {"none", "sphere_0.75kg", "sphere_2.25kg"};
  const json small_spgp = {{"pseudo_inputs", 10}, {"iterations", 3}};
  for (const json& params :
       {json{{"models", "true"}, {"conditions", conditions}},
        json{{"models", "spgp"}, {"conditions", conditions}, {"spgp", small_spgp}},
        json{{"models", "spgp"},
             {"conditions", conditions},
             {"spgp", small_spgp},
             {"controller", "composite"},
             {"dimensions", 2}}}) {
    harness::CellMethod cm(
        Cell("pidm", params, json{{"type", "static"}, {"payload", "sphere_1.25kg"}}, ep).config,
        methods::BuiltinMethods());
    harness::Method& m = cm.method();
    const int n = cm.arm().nq;
    Eigen::VectorXd q(n), qd(n), qdd(n), predicted(n);
    // each condition one period of samples, its torques a smooth function of the state
    std::vector<harness::TrainingSet> sets;
    for (std::size_t i = 0; i < cm.training_phases().size(); ++i) {
      harness::TrainingSet set;
      set.request = cm.training_phases()[i];
      for (long k = 0; k < cm.trajectory().period_steps(); ++k) {
        harness::Sample s;
        cm.trajectory().At(k, q, qd, qdd);
        s.q = q;
        s.qd = qd;
        s.qdd = qdd;
        s.tau =
            (1.0 + 0.5 * static_cast<double>(i)) * (q.array().sin() + 0.1 * qdd.array()).matrix();
        set.samples.push_back(s);
      }
      sets.push_back(std::move(set));
    }
    m.Train(sets);
    harness::ControlInput in;
    harness::ControlOutput out;
    harness::Sample s;
    auto step = [&](long k) {
      cm.trajectory().At(k, q, qd, qdd);
      in.q = in.q_des = s.q = q;
      in.qd = in.qd_des = s.qd = qd;
      in.qdd = in.qdd_des = s.qdd = qdd;
      s.tau = q.array().sin().matrix();
      m.Control(in, &out);
      m.Observe(s, (k & 1) == 0, predicted);
    };
    step(0);
    test::StartCountingAllocations();
    for (long k = 1; k < 300; ++k) step(k);
    EXPECT_EQ(test::StopCountingAllocations(), 0) << params.dump();
    EXPECT_TRUE(out.tau_ff.allFinite());
  }
}

TEST(PidmTest, BadParametersNameTheSweepEntry) {
  const auto expect_error = test::ExpectMethodEntryError;
  const json three = {"none", "sphere_0.75kg", "sphere_2.25kg"};
  expect_error("pidm", {{"conditions", three}, {"dimensions", 4}}, "static_1kg",
               "methods[0].params", "J = 4 is more than the 3 conditions");
  expect_error("pidm", {{"forgetting", 0.0}}, "static_1kg", "methods[0].params.forgetting",
               "must be in (0, 1]");
  expect_error("pidm", {{"forgetting", 1.5}}, "static_1kg", "methods[0].params.forgetting",
               "must be in (0, 1]");
  expect_error("pidm", {{"conditions", json::array()}}, "static_1kg",
               "methods[0].params.conditions", "at least 2 payloads");
  expect_error("pidm", {{"explained", 0.0}}, "static_1kg", "methods[0].params.explained",
               "must be in (0, 1]");
  expect_error("pidm", {{"spgp", {{"pseudo_inputs", 0}}}}, "static_1kg", "methods[0].params",
               "spgp.pseudo_inputs");
  expect_error("pidm", {{"sample_interval", 1.0}}, "static_1kg", "methods[0].params",
               "fewer than spgp.pseudo_inputs");
  // durations counted in control steps: within a step and the span they divide (3e6 s once
  // overflowed an int into an update every step)
  expect_error("pidm", {{"update_interval", 3e6}}, "static_1kg",
               "methods[0].params.update_interval",
               "3e+06 s is longer than the test episode (80 s)");
  expect_error("pidm", {{"update_interval", 1e6}}, "static_1kg",
               "methods[0].params.update_interval", "is longer than the test episode");
  expect_error("pidm", {{"update_interval", 1e-4}}, "static_1kg",
               "methods[0].params.update_interval",
               "0.0001 s is shorter than a control step (episode.dt, 0.001 s)");
  expect_error("pidm", {{"sample_interval", 3e6}}, "static_1kg",
               "methods[0].params.sample_interval", "is longer than a recorded phase");
  expect_error("spgp-test", {{"sample_interval", 3e6}}, "sudden_1kg",
               "methods[0].params.sample_interval", "is longer than a recorded phase");
  expect_error("spgp-test", {{"sample_interval", 1e-5}}, "sudden_1kg",
               "methods[0].params.sample_interval", "is shorter than a control step");
  // a count of training periods beyond what the machine could record
  expect_error("pidm", {{"training_iterations", 2147483647}}, "static_1kg",
               "methods[0].params.training_iterations", "control steps");
}

// spgp-test learns one test condition: a static or sudden load; random switching among several
// and the continuous schedules are not applicable
TEST(PidmTest, SpgpTestAppliesToOneTestCondition) {
  const json doc = {{"name", "x"},
                    {"robots", {"arm3"}},
                    {"methods", {"spgp-test"}},
                    {"loads", {"static_1kg", "sudden_1kg", "switch_3", "drifting_mass"}},
                    {"noise", {0}},
                    {"seeds", {1u}}};
  const harness::Sweep sweep =
      harness::ParseSweep(doc, "sweep.json", methods::BuiltinMethods(),
                          harness::BuiltinSweepResolvers(), test::AssetsDir());
  ASSERT_EQ(sweep.cells.size(), 4u);
  ASSERT_EQ(sweep.not_applicable.size(), 2u);
  EXPECT_EQ(sweep.cells[0].not_applicable, "");
  EXPECT_EQ(sweep.cells[1].not_applicable, "");
  EXPECT_EQ(sweep.not_applicable[0].labels.load, "switch_3");
  EXPECT_EQ(sweep.not_applicable[0].not_applicable,
            "learns one test condition (the load's last context); random switching has several");
  EXPECT_EQ(sweep.not_applicable[1].not_applicable,
            "works on discrete contexts; the continuous load schedule has none");
}

}  // namespace
}  // namespace adb
