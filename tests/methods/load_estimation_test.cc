// Load estimation (paper 001): which parameters of arm3's last link its trajectory identifies,
// the regressor from reference models against the analytic one, and the methods end to end.

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "common/config_error.h"
#include "common/rng.h"
#include "estimate/identifiability.h"
#include "estimate/least_squares.h"
#include "estimate/reference_regressor.h"
#include "fixture.h"
#include "harness/episode.h"
#include "harness/episode_config.h"
#include "harness/load_schedule.h"
#include "harness/method.h"
#include "harness/sweep_config.h"
#include "harness/trajectory.h"
#include "learn/alloc_counter.h"  // tests/learn
#include "methods/builtin.h"
#include "sim/dynamics.h"

namespace adb {
namespace {

using nlohmann::json;

// the analytic regressor of `link` stacked over one period of the robot entry's trajectory
estimate::IdentifiabilityReport ClassifyOnTrajectory(const std::string& robot_name, int link) {
  const json robot =
      harness::ResolveRobotEntry(robot_name, "s.json", "robots[0]", test::AssetsDir());
  const sim::ArmModel arm = harness::RobotModel(robot);
  const int n = arm.nq;
  Eigen::VectorXd q0(n), amp(n);
  for (int i = 0; i < n; ++i) {
    q0[i] = robot["q0"][i].get<double>();
    amp[i] = robot["amplitude"][i].get<double>();
  }
  const harness::Trajectory traj =
      harness::Trajectory::JointSines(q0, amp, robot["period"].get<double>(), 1e-3);
  sim::DynamicsData dyn(arm);
  estimate::IdentifiabilityAccumulator acc(harness::kNumInertialParams);
  Eigen::VectorXd q(n), qd(n), qdd(n);
  MatrixUpTo7x10d Y;
  for (long k = 0; k < traj.period_steps(); k += 8) {
    traj.At(k, q, qd, qdd);
    sim::LinkRegressor(arm, &dyn, link < 0 ? n - 1 : link, q, qd, qdd, &Y);
    acc.Add(Y);
  }
  return acc.Classify();
}

// A hand derivation on arm3: joints 1 and 2 held (the arm horizontal, q1 = 0) and only joint 3
// (axis z of the hand) moving. The hand then rotates about a fixed vertical axis, so its
// angular momentum about its origin is (Ixz, Iyz, Izz) w: Ixx, Iyy and Ixy never enter. Its
// centre of mass moves in a horizontal plane; gravity acts on joint 1 (axis y) through the mass
// at the wrist's lever and through m cx, m cy as q3 turns, while m cz only changes the height,
// which moves no joint. So m, mcx, mcy (gravity and the inertial forces in the plane), ixz, iyz
// (the angular momentum's horizontal part, felt by joint 1) and izz are identifiable; mcz, ixx,
// ixy and iyy are not.
TEST(LoadEstimationTest, ClassificationMatchesTheHandDerivationForAWristOnlyMotion) {
  const sim::ArmModel arm = test::MakeThreeLinkArm();
  sim::DynamicsData dyn(arm);
  estimate::IdentifiabilityAccumulator acc(harness::kNumInertialParams);
  Eigen::VectorXd q(3), qd(3), qdd(3);
  MatrixUpTo7x10d Y;
  for (int k = 0; k < 2000; ++k) {
    const double t = 1e-3 * k, w = 2.0 * M_PI / 2.0;
    q << 0.0, 0.3, 0.8 * std::sin(w * t);
    qd << 0.0, 0.0, 0.8 * w * std::cos(w * t);
    qdd << 0.0, 0.0, -0.8 * w * w * std::sin(w * t);
    sim::LinkRegressor(arm, &dyn, 2, q, qd, qdd, &Y);
    acc.Add(Y);
  }
  const estimate::IdentifiabilityReport r = acc.Classify();
  using estimate::Identifiability;
  const Identifiability I = Identifiability::kIdentifiable, U = Identifiability::kUnidentifiable;
  const std::vector<Identifiability> expected = {I, I, I, U, U, U, I, U, I, I};
  for (int k = 0; k < harness::kNumInertialParams; ++k) {
    EXPECT_EQ(r.classes[k], expected[k])
        << harness::kInertialParamNames[k] << ": " << estimate::IdentifiabilityName(r.classes[k]);
  }
  EXPECT_EQ(r.rank, 6);
}

// On the sweeps' trajectory (all three joints moving) the hand's angular velocity spans all
// three of its axes (joint 1's y axis turns in the hand's x-y plane with q2 + q3, joints 2 and 3
// add z) and the pitch tilts gravity in the hand frame: all ten parameters of arm3's last link
// are identifiable, and of iiwa14's. (On the arm of paper 001 only m, m l_y and I_xx of the five
// non-zero ones were.)
TEST(LoadEstimationTest, TheSweepTrajectoryIdentifiesEveryParameterOfTheLastLink) {
  for (const char* robot : {"arm3", "iiwa14"}) {
    const estimate::IdentifiabilityReport r = ClassifyOnTrajectory(robot, -1);
    EXPECT_EQ(r.rank, 10) << robot << ": singular values " << r.singular_values.transpose();
    EXPECT_EQ(r.identifiable().size(), 10u) << robot;
    // well separated, not just above the tolerance
    EXPECT_GT(r.singular_values.minCoeff(), 0.05) << robot;
  }
}

// With the arm's true dynamics under eleven references of independent parameters, eq. 13
// gives the analytic regressor: the load-free part c = ID(no load) - Y pi_hand and the ten
// columns of the hand's regressor, to 1e-8 on random states. Least squares on it recovers a
// novel load's parameters to 1e-6.
TEST(LoadEstimationTest, TrueModelsGiveTheAnalyticRegressorAndLeastSquaresTheLoad) {
  const json robot = harness::ResolveRobotEntry("arm3", "s.json", "robots[0]", test::AssetsDir());
  const sim::ArmModel arm = harness::RobotModel(robot);
  const int n = arm.nq, link = n - 1;
  Rng rng(11);
  std::vector<std::vector<sim::Payload>> refs;
  Eigen::MatrixXd P(10, 11);
  for (int i = 0; i < 11; ++i) {
    refs.push_back({test::MakeRandomPayload(link, &rng)});
    P.col(i) = sim::LinkInertialParameters(arm, refs.back(), link);
  }
  const estimate::ReferenceRegressor ref = estimate::ReferenceRegressor::Labeled(P);
  std::vector<std::unique_ptr<sim::DynamicsData>> dyn;
  for (const auto& r : refs) {
    dyn.push_back(std::make_unique<sim::DynamicsData>(arm));
    sim::SetPayloads(arm, dyn.back().get(), r);
  }
  sim::DynamicsData nominal(arm), novel(arm);
  const std::vector<sim::Payload> load = {test::MakeRandomPayload(link, &rng)};
  sim::SetPayloads(arm, &novel, load);
  const Vector10d own = sim::LinkInertialParameters(arm, {}, link);
  const Vector10d truth = sim::LinkInertialParameters(arm, load, link);
  estimate::ModelOutputs G(n, 11);
  estimate::RegressorEstimate Yhat(n, 11);
  Eigen::VectorXd tau(n), c(n), tau_novel(n);
  MatrixUpTo7x10d Y;
  Eigen::VectorXd mean = P.rowwise().mean(), scale = P.cwiseAbs().rowwise().maxCoeff();
  estimate::SqrtInformationLeastSquares ls(10, {}, mean, scale);
  for (int s = 0; s < 200; ++s) {
    const test::RandomState x = test::MakeRandomState(arm, &rng);
    for (int i = 0; i < 11; ++i) {
      sim::InverseDynamics(arm, dyn[i].get(), x.q, x.qd, x.qdd, tau);
      G.col(i) = tau;
    }
    ref.Apply(G, Yhat);
    sim::InverseDynamics(arm, &nominal, x.q, x.qd, x.qdd, c);
    sim::LinkRegressor(arm, &nominal, link, x.q, x.qd, x.qdd, &Y);
    c -= Y * own;
    ASSERT_TRUE(test::CompareMatrices(Yhat.col(0), c, 1e-8)) << "state " << s;
    ASSERT_TRUE(test::CompareMatrices(Yhat.rightCols(10), Y, 1e-8)) << "state " << s;
    sim::InverseDynamics(arm, &novel, x.q, x.qd, x.qdd, tau_novel);
    ls.Update(Yhat.rightCols(10), tau_novel - Yhat.col(0));
  }
  Eigen::VectorXd pi(10);
  ls.Estimate(pi);
  EXPECT_TRUE(test::CompareMatrices(pi, truth, 1e-6));
}

// the method's cell with its reference loads resolved as the sweep parser does
harness::CellSpec LoadEstCell(const std::string& method, json params, const json& load,
                              double noise, std::uint64_t seed, const json& episode) {
  const json robot =
      harness::ResolveRobotEntry(json{{"name", "arm3"}}, "", "robots[0]", test::AssetsDir());
  const harness::MethodRegistry& reg = methods::BuiltinMethods();
  json validated = reg.ValidateParams(*reg.Find(method), params, "", "methods[0]");
  if (validated.contains("reference_loads")) {
    for (json& r : validated["reference_loads"]) {
      r = harness::ResolvePayloadEntry(r, "", "reference_loads", test::AssetsDir(), {robot});
    }
  }
  harness::CellSpec c;
  c.id = "test";
  c.config = {{"robot", robot},
              {"method", {{"name", method}, {"params", validated}}},
              {"load", harness::ResolveLoadEntry(load, "", "loads[0]", test::AssetsDir(), {robot})},
              {"noise", harness::ResolveNoiseEntry(noise, "", "noise[0]")},
              {"seed", seed},
              {"episode", harness::ResolveEpisodeSettings(episode, "", "episode")}};
  return c;
}

const json kFive = {"m", "mcx", "ixx", "iyy", "izz"};

// Through a real episode with the true models per reference load and no sensor noise: the
// default parameters are the five the references differ in, the mass estimate of a random
// static load ends within 2 % of the truth, and control with it beats PD by far
TEST(LoadEstimationTest, TrueModelsEstimateARandomLoadInAnEpisode) {
  const json ep = {{"iterations", 3}, {"pd_iterations", 1}, {"series_points", 200}};
  const harness::CellOutcome o = harness::RunEpisode(
      LoadEstCell("load-est", {{"models", "true"}}, "paper001_random_load", 0.0, 4, ep),
      methods::BuiltinMethods());
  ASSERT_EQ(o.status, harness::CellStatus::kOk) << o.error;
  EXPECT_EQ(o.metrics["method"]["estimated_parameters"], kFive);
  const json& s = o.metrics["summary"];
  for (const char* p : {"m", "mcx", "ixx", "iyy", "izz"}) {
    EXPECT_LT(s["load_param_nmse." + std::string(p)].get<double>(), 1e-6) << p;
  }
  const json& mass = o.series["estimates"]["load.hand.m"];
  ASSERT_FALSE(mass.is_null()) << o.series["estimates"].dump().substr(0, 400);
  const double est = mass["estimate"].back().get<double>(),
               truth = mass["truth"].back().get<double>();
  EXPECT_NEAR(est, truth, 0.02 * truth);
  EXPECT_LT(s["feedback_ratio"].get<double>(), 0.2);
}

// Control and Observe of the load-estimation methods allocate nothing per step, with learned
// reference models (trained online for a period) and with the analytic regressor, LS and RLS
TEST(LoadEstimationTest, ControlStepsDoNotAllocate) {
  if (!test::AllocationsAreCounted()) GTEST_SKIP() << "allocations are not counted here";
  const json ep = {{"iterations", 1}, {"pd_iterations", 0}};
  for (const auto& [method, params] : std::vector<std::pair<std::string, json>>{
           {"load-est", {{"estimator", "rls"}}},
           {"load-est", {{"estimator", "ls"}}},
           {"load-est-unlabeled", json::object()},
           {"adaptive-analytic", {{"estimator", "rls"}}},
           {"load-est", {{"estimator", "consistent"}}},
           {"adaptive-analytic", {{"estimator", "consistent"}}}}) {
    harness::CellMethod cm(LoadEstCell(method, params, "paper001_random_load", 0.0, 1, ep).config,
                           methods::BuiltinMethods());
    harness::Method& m = cm.method();
    const int n = cm.arm().nq;
    Eigen::VectorXd q(n), qd(n), qdd(n), predicted(n);
    harness::Sample s;
    for (std::size_t i = 0; i < cm.training_phases().size(); ++i) {
      for (long k = 0; k < 2000; ++k) {
        cm.trajectory().At(k, q, qd, qdd);
        s.q = q;
        s.qd = qd;
        s.qdd = qdd;
        s.tau = Eigen::VectorXd::Constant(n, 0.1 * static_cast<double>(i + 1));
        m.ObserveTraining(static_cast<int>(i), s);
      }
    }
    harness::ControlInput in;
    harness::ControlOutput out;
    auto step = [&](long k) {
      cm.trajectory().At(k, q, qd, qdd);
      in.q = in.q_des = s.q = q;
      in.qd = in.qd_des = s.qd = qd;
      in.qdd = in.qdd_des = s.qdd = qdd;
      s.tau = Eigen::VectorXd::Constant(n, 0.3);
      m.Control(in, &out);
      m.Observe(s, (k & 1) == 0, predicted);
    };
    step(0);
    test::StartCountingAllocations();
    for (long k = 1; k < 300; ++k) step(k);
    EXPECT_EQ(test::StopCountingAllocations(), 0) << method << " " << params.dump();
  }
}

// The consistent estimator in an episode, noise-free: adaptive-analytic estimates all ten
// parameters of the hand with its load, every test step's estimate is a physical body, the
// five non-zero ones are recovered; load-est with the true reference models estimates the five
// the references differ in (the others pinned) and recovers them as well. RLS reports its share
// of consistent steps too.
TEST(LoadEstimationTest, TheConsistentEstimatorStaysPhysicalAndRecoversTheLoad) {
  const json ep = {{"iterations", 3}, {"pd_iterations", 1}, {"series_points", 50}};
  {
    const harness::CellOutcome o =
        harness::RunEpisode(LoadEstCell("adaptive-analytic", {{"estimator", "consistent"}},
                                        "paper001_random_load", 0.0, 4, ep),
                            methods::BuiltinMethods());
    ASSERT_EQ(o.status, harness::CellStatus::kOk) << o.error;
    EXPECT_EQ(o.metrics["method"]["estimated_parameters"].size(), 10u);
    const json& s = o.metrics["summary"];
    EXPECT_EQ(s["physically_consistent"].get<double>(), 1.0);
    for (const char* p : {"m", "mcx", "ixx", "iyy", "izz"}) {
      EXPECT_LT(s["load_param_nmse." + std::string(p)].get<double>(), 1e-6) << p;
    }
    EXPECT_EQ(o.costs["parameters"].get<long>(), 10 + 55);
  }
  {
    const harness::CellOutcome o = harness::RunEpisode(
        LoadEstCell("load-est", {{"models", "true"}, {"estimator", "consistent"}},
                    "paper001_random_load", 0.0, 4, ep),
        methods::BuiltinMethods());
    ASSERT_EQ(o.status, harness::CellStatus::kOk) << o.error;
    EXPECT_EQ(o.metrics["method"]["estimated_parameters"], kFive);
    const json& s = o.metrics["summary"];
    EXPECT_EQ(s["physically_consistent"].get<double>(), 1.0);
    // (the cell's time-averaged squared errors after the settling window: the inertias, of
    // order 1e-2 kg m^2, converge more slowly under the adaptive observation noise)
    for (const char* p : {"m", "mcx"}) {
      EXPECT_LT(s["load_param_nmse." + std::string(p)].get<double>(), 1e-6) << p;
    }
    for (const char* p : {"ixx", "iyy", "izz"}) {
      EXPECT_LT(s["load_param_nmse." + std::string(p)].get<double>(), 1e-5) << p;
    }
  }
  {
    const harness::CellOutcome o =
        harness::RunEpisode(LoadEstCell("adaptive-analytic", {{"estimator", "rls"}},
                                        "paper001_random_load", 0.0, 4, ep),
                            methods::BuiltinMethods());
    ASSERT_EQ(o.status, harness::CellStatus::kOk) << o.error;
    const double share = o.metrics["summary"]["physically_consistent"].get<double>();
    EXPECT_GE(share, 0.0);
    EXPECT_LE(share, 1.0);
  }
  {
    // a transformed load is no body: no share
    const harness::CellOutcome o = harness::RunEpisode(
        LoadEstCell("load-est-unlabeled", {{"models", "true"}}, "paper001_random_load", 0.0, 4, ep),
        methods::BuiltinMethods());
    ASSERT_EQ(o.status, harness::CellStatus::kOk) << o.error;
    EXPECT_FALSE(o.metrics["summary"].contains("physically_consistent"));
  }
}

// A sweep with a bad load-est entry stops at parse time naming the entry
TEST(LoadEstimationTest, BadParametersNameTheSweepEntry) {
  auto parse = [](const json& method) {
    const json doc = {{"robots", json::array({"arm3"})},
                      {"methods", json::array({method})},
                      {"loads", json::array({"paper001_random_load"})},
                      {"noise", json::array({0.0})},
                      {"seeds", json::array({1u})}};
    harness::ParseSweep(doc, "bad.json", methods::BuiltinMethods(),
                        harness::BuiltinSweepResolvers(methods::BuiltinMethods()),
                        test::AssetsDir());
  };
  auto expect_error = [&](const json& method, const std::string& path, const std::string& text) {
    try {
      parse(method);
      ADD_FAILURE() << "no error for " << method.dump();
    } catch (const ConfigError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("bad.json: " + path), std::string::npos) << what;
      EXPECT_NE(what.find(text), std::string::npos) << what;
    }
  };
  expect_error({{"name", "load-est"}, {"params", {{"estimator", "rls"}, {"forgetting", 1.5}}}},
               "methods[0].params.forgetting", "(0, 1]");
  expect_error({{"name", "load-est"}, {"params", {{"forgetting", 0.0}}}},
               "methods[0].params.forgetting", "(0, 1]");
  expect_error({{"name", "load-est"},
                {"params", {{"reference_loads", {"ref_load_a", "ref_load_b", "ref_load_c"}}}}},
               "methods[0].params", "cannot determine");
  expect_error({{"name", "load-est"}, {"params", {{"link", "elbow"}}}}, "methods[0].params",
               "'elbow' is not a link of the robot");
  expect_error(
      {{"name", "load-est"},
       {"params",
        {{"reference_loads",
          {"ref_load_a", "ref_load_b", "ref_load_c", "ref_load_d", "ref_load_e", "ref_load_b"}}}}},
      "methods[0].params.reference_loads[5]", "the same payload as");
  expect_error({{"name", "load-est"}, {"params", {{"parameters", {"m", "mass"}}}}},
               "methods[0].params.parameters", "unknown parameter");
  expect_error({{"name", "load-est"}, {"params", {{"parameters", {"m", "mcx"}}}}},
               "methods[0].params", "differ in ixx");
  expect_error({{"name", "load-est"}, {"params", {{"reference_loads", {"no_such_load", "b"}}}}},
               "methods[0].params.reference_loads[0]", "no_such_load");
  expect_error({{"name", "load-est-unlabeled"}, {"params", {{"estimator", "consistent"}}}},
               "methods[0].params", "transformed load");
  expect_error({{"name", "adaptive-analytic"},
                {"params", {{"estimator", "consistent"}, {"observation_std", {0.1, -1.0}}}}},
               "methods[0].params.observation_std", "positive");
  expect_error({{"name", "adaptive-analytic"},
                {"params", {{"estimator", "consistent"}, {"process_std", 1.0}}}},
               "methods[0].params.process_std", "[0, 1)");
  // and a good one parses
  EXPECT_NO_THROW(parse(json("load-est")));
  EXPECT_NO_THROW(parse(json("adaptive-analytic")));
  EXPECT_NO_THROW(parse(json("load-est-unlabeled")));
}

}  // namespace
}  // namespace adb
