// The per-control-step cost of the load-estimation methods (paper 001): Control (m reference
// model predictions at the desired state, the regressor, the feed-forward) and Observe (m
// predictions at the measured state, the regressor, the least-squares or RLS update and the
// estimate), with reference models trained as in a sweep; beside the analytic baseline and the
// estimators' core alone (the RLS and the consistent update of the iiwa14's hand); and the step
// of pidm (paper 002) on the iiwa14.

#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "common/build_info.h"
#include "estimate/consistent_estimator.h"
#include "estimate/least_squares.h"
#include "estimate/reference_regressor.h"
#include "harness/episode.h"
#include "harness/episode_config.h"
#include "methods/builtin.h"
#include "sim/dynamics.h"

namespace adb {
namespace {

using nlohmann::json;

const std::string kAssets = std::string(adb::build::SourceDir()) + "/assets";

// a cell of `method` on `robot` under `load`, noise-free
json MakeConfig(const std::string& method, const json& params,
                const std::string& robot_name = "arm3",
                const std::string& load = "paper001_random_load") {
  const json robot = harness::ResolveRobotEntry(robot_name, "", "robots[0]", kAssets);
  const harness::MethodRegistry& reg = methods::BuiltinMethods();
  json p = reg.ValidateParams(*reg.Find(method), params, "", "methods[0]");
  for (const char* list : {"reference_loads", "conditions"}) {
    if (!p.contains(list)) continue;
    for (json& r : p[list]) r = harness::ResolvePayloadEntry(r, "", list, kAssets, {robot});
  }
  return {{"robot", robot},
          {"method", {{"name", method}, {"params", p}}},
          {"load", harness::ResolveLoadEntry(load, "", "loads[0]", kAssets, {robot})},
          {"noise", harness::ResolveNoiseEntry(0.0, "", "noise[0]")},
          {"seed", 1},
          {"episode", harness::ResolveEpisodeSettings(nullptr, "", "episode")}};
}

// the sample of step k along the trajectory with `payloads` mounted (true torques)
struct SampleSource {
  SampleSource(const harness::CellMethod& cm, const std::vector<sim::Payload>& payloads)
      : traj(cm.trajectory()),
        arm(cm.arm()),
        dyn(arm),
        q(arm.nq),
        qd(arm.nq),
        qdd(arm.nq),
        tau(arm.nq) {
    sim::SetPayloads(arm, &dyn, payloads);
  }
  void At(long k, harness::Sample* s) {
    traj.At(k, q, qd, qdd);
    sim::InverseDynamics(arm, &dyn, q, qd, qdd, tau);
    s->q = q;
    s->qd = qd;
    s->qdd = qdd;
    s->tau = tau;
  }
  const harness::Trajectory& traj;
  const sim::ArmModel& arm;
  sim::DynamicsData dyn;
  Eigen::VectorXd q, qd, qdd, tau;
};

// the timed loop: Control and Observe (every other sample held out) along the trajectory
void StepLoop(benchmark::State& state, harness::CellMethod& cm, SampleSource* test) {
  harness::Method& m = cm.method();
  const long period = cm.trajectory().period_steps();
  harness::Sample s;
  harness::ControlInput in;
  harness::ControlOutput out;
  Eigen::VectorXd predicted(cm.arm().nq);
  long k = 0;
  for (auto _ : state) {
    test->At(k, &s);
    in.q = in.q_des = s.q;
    in.qd = in.qd_des = s.qd;
    in.qdd = in.qdd_des = s.qdd;
    m.Control(in, &out);
    benchmark::DoNotOptimize(out.tau_ff.data());
    m.Observe(s, (k & 1) == 0, predicted);
    k = (k + 1) % period;
  }
  state.SetItemsProcessed(state.iterations());
}

// Control + Observe of one step, after each reference model learned two periods online
void RunMethodStep(benchmark::State& state, const std::string& method, const json& params) {
  harness::CellMethod cm(MakeConfig(method, params), methods::BuiltinMethods());
  harness::Method& m = cm.method();
  harness::Sample s;
  const long period = cm.trajectory().period_steps();
  for (std::size_t i = 0; i < cm.training_phases().size(); ++i) {
    SampleSource phase(cm, cm.training_phases()[i].payloads);
    for (long k = 0; k < 2 * period; ++k) {
      phase.At(k, &s);
      m.ObserveTraining(static_cast<int>(i), s);
    }
  }
  sim::Payload load;
  load.name = "load";
  load.link = cm.arm().nq - 1;
  load.inertia.mass = 1.2;
  load.inertia.com = Eigen::Vector3d(0.32, 0.0, 0.0);
  load.inertia.inertia = 1.2 * 6e-4 * Eigen::Matrix3d::Identity();
  SampleSource test(cm, {load});
  StepLoop(state, cm, &test);
}

const json kFive = {"m", "mcx", "ixx", "iyy", "izz"};

void BM_LoadEstStepLs(benchmark::State& st) {
  RunMethodStep(st, "load-est", {{"parameters", kFive}});
}
void BM_LoadEstStepRls(benchmark::State& st) {
  RunMethodStep(st, "load-est", {{"parameters", kFive}, {"estimator", "rls"}});
}
void BM_LoadEstUnlabeledStep(benchmark::State& st) {
  RunMethodStep(
      st, "load-est-unlabeled",
      {{"reference_loads",
        {"ref_load_a", "ref_load_b", "ref_load_c", "ref_load_d", "ref_load_e", "ref_load_f"}}});
}
void BM_AdaptiveAnalyticStep(benchmark::State& st) {
  RunMethodStep(st, "adaptive-analytic", {{"parameters", kFive}, {"estimator", "rls"}});
}
BENCHMARK(BM_LoadEstStepLs)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_LoadEstStepRls)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_LoadEstUnlabeledStep)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_AdaptiveAnalyticStep)->Unit(benchmark::kMicrosecond);

// pidm (paper 002) on the iiwa14 with the ten hand conditions, each recorded for one period:
// Control (computed torque: the J eigen-models at two inputs) and Observe (at the measured
// state, an RLS update of the weights every 10 steps)
void RunPidmStep(benchmark::State& state, const json& params) {
  json p = params;
  json conditions = json::array();
  for (int c = 1; c <= 10; ++c) conditions.push_back("p002_hand_c" + std::to_string(c));
  p["conditions"] = conditions;
  harness::CellMethod cm(MakeConfig("pidm", p, "iiwa14", "paper002_hand_bag"),
                         methods::BuiltinMethods());
  harness::Method& m = cm.method();
  const long period = cm.trajectory().period_steps();
  std::vector<harness::TrainingSet> sets;
  for (const harness::TrainingRequest& r : cm.training_phases()) {
    SampleSource phase(cm, r.payloads);
    harness::TrainingSet set;
    set.request = r;
    set.samples.resize(static_cast<std::size_t>(period));
    for (long k = 0; k < period; ++k) phase.At(k, &set.samples[static_cast<std::size_t>(k)]);
    sets.push_back(std::move(set));
  }
  m.Train(sets);
  SampleSource test(cm, cm.training_phases()[5].payloads);
  StepLoop(state, cm, &test);
}
void BM_PidmStepSpgp(benchmark::State& st) {
  RunPidmStep(st, {{"dimensions", st.range(0)},
                   {"spgp", {{"pseudo_inputs", st.range(1)}, {"iterations", 10}}}});
}
void BM_PidmStepTrueModels(benchmark::State& st) {
  RunPidmStep(st, {{"dimensions", 3}, {"models", "true"}});
}
BENCHMARK(BM_PidmStepSpgp)
    ->Args({1, 50})
    ->Args({3, 50})
    ->Args({3, 100})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PidmStepTrueModels)->Unit(benchmark::kMicrosecond);

// the estimators' core alone: the regressor from m = p + 1 model outputs and one RLS update
// and estimate, for p parameters, 3 joints
void BM_RegressorAndRlsUpdate(benchmark::State& st) {
  const int p = static_cast<int>(st.range(0)), m = p + 1, n = 3;
  const Eigen::MatrixXd P = Eigen::MatrixXd::Random(p, m);
  const estimate::ReferenceRegressor ref = estimate::ReferenceRegressor::Labeled(P);
  estimate::LeastSquaresOptions options;
  options.forgetting = 0.999;
  options.ridge = 1e-6;
  estimate::SqrtInformationLeastSquares ls(p, options, Eigen::VectorXd::Zero(p),
                                           Eigen::VectorXd::Ones(p));
  estimate::ModelOutputs G = estimate::ModelOutputs::Random(n, m);
  estimate::RegressorEstimate Y(n, p + 1);
  estimate::ParamVector theta(p);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, estimate::kMaxUpdateRows,
                estimate::kMaxLinearParams>
      rows(n, p);
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, estimate::kMaxUpdateRows, 1> r(n);
  const Eigen::VectorXd tau = Eigen::VectorXd::Random(n);
  for (auto _ : st) {
    ref.Apply(G, Y);
    rows = Y.rightCols(p);
    r = tau - Y.col(0);
    ls.Update(rows, r);
    ls.Estimate(theta);
    benchmark::DoNotOptimize(theta.data());
    G(0, 0) += 1e-9;
  }
}
BENCHMARK(BM_RegressorAndRlsUpdate)->Arg(3)->Arg(5)->Arg(10);

// one update of the ten inertial parameters of the iiwa14's last link on its analytic
// regressor (7 rows, precomputed along the sweep trajectory): today's RLS (update and
// estimate) against the consistent estimator (extended Kalman filter on log-Cholesky
// coordinates, estimate included)
struct IiwaRows {
  IiwaRows() {
    harness::CellMethod cm(MakeConfig("pd", json::object(), "iiwa14", "compare_random_load"),
                           methods::BuiltinMethods());
    const sim::ArmModel& arm = cm.arm();
    sim::DynamicsData dyn(arm);
    Eigen::VectorXd q(arm.nq), qd(arm.nq), qdd(arm.nq);
    const long period = cm.trajectory().period_steps();
    sim::Payload load;
    load.link = arm.nq - 1;
    load.inertia.mass = 1.2;
    load.inertia.com = Eigen::Vector3d(0.05, 0.0, 0.08);
    load.inertia.inertia = 1.2 * 6e-4 * Eigen::Matrix3d::Identity();
    truth = sim::LinkInertialParameters(arm, {load}, arm.nq - 1);
    nominal = sim::LinkInertialParameters(arm, {}, arm.nq - 1);
    for (int i = 0; i < kRows; ++i) {
      cm.trajectory().At(i * period / kRows, q, qd, qdd);
      sim::LinkRegressor(arm, &dyn, arm.nq - 1, q, qd, qdd, &Y[i]);
      r[i] = Y[i] * truth;
    }
  }
  static constexpr int kRows = 64;
  MatrixUpTo7x10d Y[kRows];
  VectorUpTo7d r[kRows];
  Vector10d truth, nominal;
};

void BM_InertiaUpdateRls10Iiwa(benchmark::State& st) {
  const IiwaRows rows;
  estimate::LeastSquaresOptions options;
  options.forgetting = 0.995;
  options.ridge = 1e-6;
  Eigen::VectorXd scale = rows.nominal.cwiseAbs().cwiseMax(1e-3);
  estimate::SqrtInformationLeastSquares ls(10, options, rows.nominal, scale);
  estimate::ParamVector theta(10);
  int i = 0;
  for (auto _ : st) {
    ls.Update(rows.Y[i], rows.r[i]);
    ls.Estimate(theta);
    benchmark::DoNotOptimize(theta.data());
    i = (i + 1) % IiwaRows::kRows;
  }
  st.SetItemsProcessed(st.iterations());
}

void BM_InertiaUpdateConsistent10Iiwa(benchmark::State& st) {
  const IiwaRows rows;
  estimate::ConsistentEstimatorOptions options;
  options.iterations = static_cast<int>(st.range(0));
  estimate::LogCholeskyVector sd;
  sd << 1.0, 1.0, 1.0, 1.0, 0.05, 0.05, 0.05, 0.1, 0.1, 0.1;
  estimate::ConsistentInertiaEstimator est(rows.nominal, sd, options);
  const VectorUpTo7d sigma = VectorUpTo7d::Constant(rows.Y[0].rows(), 0.1);
  int i = 0;
  for (auto _ : st) {
    est.Update(rows.Y[i], rows.r[i], sigma);
    benchmark::DoNotOptimize(est.estimate().data());
    i = (i + 1) % IiwaRows::kRows;
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_InertiaUpdateRls10Iiwa);
BENCHMARK(BM_InertiaUpdateConsistent10Iiwa)->Arg(1)->Arg(2);

}  // namespace
}  // namespace adb

BENCHMARK_MAIN();
