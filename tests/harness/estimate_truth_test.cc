// Tests for harness/estimate_truth.cc, the EstimatedQuantity builders of harness/method.h and
// the toy estimators of toy_estimators.h against them.

#include "harness/estimate_truth.h"

#include <gtest/gtest.h>

#include <cmath>

#include "fixture.h"
#include "harness/episode_config.h"
#include "harness/estimate_metrics.h"
#include "harness/load_schedule.h"
#include "learn/alloc_counter.h"
#include "toy_estimators.h"

namespace adb::harness {
namespace {

using nlohmann::json;

TEST(EstimatedQuantityTest, BuildersNameAndUnitTheQuantities) {
  const EstimatedQuantity m = MassQuantity();
  EXPECT_EQ(m.name, "mass");
  EXPECT_EQ(m.unit, "kg");
  EXPECT_EQ(m.kind, EstimateKind::kMass);
  const std::vector<EstimatedQuantity> pi = LoadParamQuantities("hand");
  ASSERT_EQ(pi.size(), 10u);
  const char* names[] = {"load.hand.m",   "load.hand.mcx", "load.hand.mcy", "load.hand.mcz",
                         "load.hand.ixx", "load.hand.ixy", "load.hand.ixz", "load.hand.iyy",
                         "load.hand.iyz", "load.hand.izz"};
  for (int k = 0; k < 10; ++k) {
    EXPECT_EQ(pi[k].name, names[k]);
    EXPECT_EQ(pi[k].param, k);
    EXPECT_EQ(pi[k].link, "hand");
    EXPECT_EQ(pi[k].size, 1);
  }
  EXPECT_EQ(pi[0].unit, "kg");
  EXPECT_EQ(pi[3].unit, "kg m");
  EXPECT_EQ(pi[9].unit, "kg m^2");
  const EstimatedQuantity w = VectorQuantity("weights", 4);
  EXPECT_EQ(w.size, 4);
  EXPECT_EQ(EstimateSize({m, w, pi[2]}), 6);
  EXPECT_THROW(LoadParamQuantity("hand", 10), std::exception);
  EXPECT_THROW(VectorQuantity("weights", 0), std::exception);
  EXPECT_THROW(VectorQuantity("load.x", 2), std::exception);
}

TEST(EstimateTruthTest, TruthIsTheMassAndTheLinksParametersWithItsLoad) {
  const sim::ArmModel arm = adb::test::MakeThreeLinkArm();
  std::vector<EstimatedQuantity> q = {VectorQuantity("w", 2), MassQuantity()};
  for (const EstimatedQuantity& p : LoadParamQuantities("forearm")) q.push_back(p);
  const EstimateTruth truth(arm, q);
  ASSERT_EQ(truth.size(), 13);
  EXPECT_FALSE(truth.has_truth(1));
  EXPECT_TRUE(truth.has_truth(2));
  Rng rng(3);
  const std::vector<sim::Payload> payloads = {adb::test::MakeRandomPayload(1, &rng),
                                              adb::test::MakeRandomPayload(2, &rng)};
  Eigen::VectorXd v(13);
  // per step: no allocation
  adb::test::StartCountingAllocations();
  truth.Compute(payloads, v);
  const long allocations = adb::test::StopCountingAllocations();
  EXPECT_EQ(allocations, 0);
  EXPECT_TRUE(std::isnan(v[0]) && std::isnan(v[1]));
  EXPECT_DOUBLE_EQ(v[2], payloads[0].inertia.mass + payloads[1].inertia.mass);
  const Vector10d pi = sim::LinkInertialParameters(arm, payloads, 1);
  for (int k = 0; k < 10; ++k) EXPECT_EQ(v[3 + k], pi[k]) << k;
  // the forearm's own mass plus the payload on it, not the one on the hand
  EXPECT_NEAR(v[3], arm.links[1].inertia.mass + payloads[0].inertia.mass, 1e-12);
  // without payloads: no mass, the bare link
  truth.Compute({}, v);
  EXPECT_EQ(v[2], 0.0);
  EXPECT_NEAR(v[3], arm.links[1].inertia.mass, 1e-15);
}

TEST(EstimateTruthTest, BadDeclarationsAreRejected) {
  const sim::ArmModel arm = adb::test::MakeThreeLinkArm();
  EXPECT_THROW(EstimateTruth(arm, {MassQuantity(), MassQuantity()}), std::exception);
  EXPECT_THROW(EstimateTruth(arm, {LoadParamQuantity("gripper", 0)}), std::exception);
  EstimatedQuantity renamed = LoadParamQuantity("hand", 3);
  renamed.name = "load.hand.m";
  EXPECT_THROW(EstimateTruth(arm, {renamed}), std::exception);
  EstimatedQuantity wide = MassQuantity();
  wide.size = 2;
  EXPECT_THROW(EstimateTruth(arm, {wide}), std::exception);
}

// the toy methods against a non-stationary random schedule, stepped like an episode: the exact
// one scores nMSE 0 on every quantity, the constant one the closed form of a constant
TEST(ToyEstimatorsTest, ExactAndConstantEstimatesScoreTheirClosedForms) {
  const sim::ArmModel arm = adb::test::MakeThreeLinkArm();
  const json robot = ResolveRobotEntry("arm3", "", "", adb::test::AssetsDir());
  MethodRegistry registry;
  test::RegisterToyEstimators(&registry);
  MethodContext ctx;
  ctx.arm = &arm;
  ctx.kp = VectorUpTo7d::Constant(3, 10.0);
  ctx.kd = VectorUpTo7d::Constant(3, 1.0);
  ctx.params = registry.ValidateParams(*registry.Find("constant_load"), json{{"mass", 1.2}},
                                       "s.json", "methods[0]");
  const std::unique_ptr<Method> constant = registry.Find("constant_load")->make(ctx);
  ctx.params = json::object();
  const std::unique_ptr<Method> exact = registry.Find("exact_load")->make(ctx);

  const std::vector<EstimatedQuantity> qe = exact->EstimatedQuantities();
  ASSERT_EQ(qe.size(), 11u);
  EXPECT_EQ(qe[0].name, "mass");
  EXPECT_EQ(qe[1].name, "load.hand.m");
  EXPECT_EQ(qe[10].name, "load.hand.izz");
  const std::vector<EstimatedQuantity> qc = constant->EstimatedQuantities();
  ASSERT_EQ(qc.size(), 2u);
  EXPECT_EQ(qc[1].kind, EstimateKind::kVector);
  const EstimateTruth truth_e(arm, qe), truth_c(arm, qc);
  ASSERT_EQ(truth_e.size(), 11);
  ASSERT_EQ(truth_c.size(), 3);

  const json load = ResolveLoadEntry(json{{"type", "random_switch_continuous"},
                                          {"mass", {0.5, 3.0}},
                                          {"com", {0.0, 0.1}},
                                          {"shape", {{"box", {0.1, 0.1, 0.1}}}},
                                          {"switch_interval", 0.5}},
                                     "", "", adb::test::AssetsDir(), {robot});
  LoadSchedule schedule(load, arm, 11);
  const long steps = 20000;
  Eigen::VectorXd ve(11), te(11), vc(3), tc(3), pred(3);
  std::vector<std::vector<double>> est_e(11), tru_e(11);
  std::vector<double> est_c, tru_c;
  const Sample sample{VectorUpTo7d::Zero(3), VectorUpTo7d::Zero(3), VectorUpTo7d::Zero(3),
                      VectorUpTo7d::Zero(3)};
  long allocations = 0;
  for (long k = 0; k < steps; ++k) {
    if (schedule.Advance(k * 1e-3, 1e-3)) {
      exact->SetTruePayloads(schedule.payloads());
      constant->SetTruePayloads(schedule.payloads());
    }
    EXPECT_FALSE(constant->Observe(sample, true, pred));
    adb::test::StartCountingAllocations();
    exact->ReadEstimates(ve);
    constant->ReadEstimates(vc);
    truth_e.Compute(schedule.payloads(), te);
    truth_c.Compute(schedule.payloads(), tc);
    allocations += adb::test::StopCountingAllocations();
    for (int i = 0; i < 11; ++i) {
      est_e[i].push_back(ve[i]);
      tru_e[i].push_back(te[i]);
    }
    est_c.push_back(vc[0]);
    tru_c.push_back(tc[0]);
    EXPECT_EQ(vc[1], static_cast<double>(k + 1));
    EXPECT_EQ(vc[2], -static_cast<double>(k + 1));
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(tru_c, tru_e[0]);
  // a load along z changes the mass, m cz and the diagonal inertias; the other parameters keep
  // the link's own values, and a truth that does not vary has no nMSE
  std::vector<std::string> varying;
  for (int i = 0; i < 11; ++i) {
    const std::optional<double> nmse = EstimateNmse(est_e[i], tru_e[i]);
    if (!nmse.has_value()) continue;
    varying.push_back(qe[i].name);
    EXPECT_EQ(*nmse, 0.0) << qe[i].name;
  }
  EXPECT_EQ(varying, (std::vector<std::string>{"mass", "load.hand.m", "load.hand.mcz",
                                               "load.hand.ixx", "load.hand.iyy", "load.hand.izz"}));
  double mean = 0.0, var = 0.0;
  for (const double x : tru_c) mean += x / steps;
  for (const double x : tru_c) var += (x - mean) * (x - mean) / steps;
  EXPECT_NEAR(*EstimateNmse(est_c, tru_c), 1.0 + (1.2 - mean) * (1.2 - mean) / var, 1e-9);
  // the exact estimate settles at once after every switch, the constant one never
  // (unless a drawn mass lies within 2 % of the jump of 1.2)
  const std::vector<double> t = [&] {
    std::vector<double> out;
    for (long k = 0; k < steps; ++k) out.push_back(k * 1e-3);
    return out;
  }();
  const std::vector<SettlingTime> se = EstimateSettlingTimes(t, est_e[0], tru_e[0], SettlingBand{});
  ASSERT_EQ(se.size(), 39u);
  for (const SettlingTime& s : se) {
    EXPECT_EQ(s.time, 0.0);
    EXPECT_FALSE(s.censored);
  }
  int censored = 0;
  for (const SettlingTime& s : EstimateSettlingTimes(t, est_c, tru_c, SettlingBand{})) {
    censored += s.censored;
  }
  EXPECT_GE(censored, 35);
}

}  // namespace
}  // namespace adb::harness
