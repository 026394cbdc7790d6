// Microbenchmarks of LWPR's Update and Predict over input dimension and model size, plus the
// fixed workloads that README.md's instruction counts are measured on (--lwpr_callgrind=...).

#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "common/build_info.h"
#include "common/rng.h"
#include "learn/lwpr.h"
#include "learn/synthetic.h"
#include "sim/dynamics.h"
#include "sim/urdf_loader.h"

#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#else
#define CALLGRIND_START_INSTRUMENTATION
#define CALLGRIND_STOP_INSTRUMENTATION
#endif

namespace adb::learn {
namespace {

// ---------------------------------------------------------------------------------------------
// models of a given input dimension and field count

// a data stream for `n_in` inputs (2: the cross function, 3k: the k-joint arm-like problem)
Dataset MakeStream(int n_in, long n, std::uint64_t seed) {
  if (n_in == 2) return MakeCrossData(n, 0.1, seed);
  return MakeArmLikeData(n_in / 3, n, 0.05, seed);
}

// one output, diagonal D, normalised inputs; init_D narrow enough that the data needs more
// than `fields` fields, which max_fields then caps
LwprConfig BenchConfig(const Dataset& d, int fields) {
  const int n_in = static_cast<int>(d.x.rows());
  LwprConfig c = DefaultLwprConfig(n_in, 1);
  const Eigen::VectorXd mean = d.x.rowwise().mean();
  c.norm_in = (d.x.colwise() - mean).cwiseAbs2().rowwise().mean().cwiseSqrt();
  // fields per unit volume grow like D^(manifold dim / 2)
  const double d0 = n_in == 2       ? 3.0 * fields
                    : fields <= 10  ? 0.5
                    : fields <= 100 ? 4.0
                    : n_in == 9     ? 150.0
                                    : 40.0;
  c.init_D = d0 * Eigen::MatrixXd::Identity(n_in, n_in);
  c.max_fields = fields;
  return c;
}

struct BenchModel {
  LwprConfig config;
  std::unique_ptr<LwprModel> model;
  Dataset stream;  // samples for the timed loop
};

// trains (once per process and shape) until the output has `fields` fields
const BenchModel& GetModel(int n_in, int fields) {
  static std::map<std::pair<int, int>, BenchModel> cache;
  auto it = cache.find({n_in, fields});
  if (it != cache.end()) return it->second;
  const Dataset train = MakeStream(n_in, 200000, 1);
  BenchModel b;
  b.config = BenchConfig(train, fields);
  b.model = std::make_unique<LwprModel>(b.config);
  LwprWorkspace ws(*b.model);
  const Eigen::MatrixXd y = train.y.topRows(1);
  for (long i = 0; i < train.size() && b.model->n_rf(0) < fields; ++i) {
    Update(b.config, b.model.get(), &ws, train.x.col(i), y.col(i));
  }
  // a little more training at the cap so the fields are trained, not just created
  for (long i = 0; i < 2000; ++i) {
    const long k = i % train.size();
    Update(b.config, b.model.get(), &ws, train.x.col(k), y.col(k));
  }
  Dataset s = MakeStream(n_in, 4096, 2);
  b.stream = Dataset{s.x, s.y.topRows(1)};
  return cache.emplace(std::make_pair(n_in, fields), std::move(b)).first->second;
}

void AddContext() {
#ifdef ADB_GIT_SHA
  benchmark::AddCustomContext("git_sha", ADB_GIT_SHA);
#endif
  benchmark::AddCustomContext("build_type", std::string(build::BuildType()));
}

void BM_LwprUpdate(benchmark::State& st) {
  const BenchModel& b = GetModel(static_cast<int>(st.range(0)), static_cast<int>(st.range(1)));
  LwprModel model = *b.model;  // a fresh copy per run; the timed loop trains it further
  LwprWorkspace ws(model);
  const long n = b.stream.size();
  long i = 0;
  for (auto _ : st) {
    Update(b.config, &model, &ws, b.stream.x.col(i), b.stream.y.col(i));
    benchmark::DoNotOptimize(ws.yp.data());
    if (++i == n) i = 0;
  }
  st.SetItemsProcessed(st.iterations());
  st.counters["fields"] = model.n_rf(0);
}

void BM_LwprPredict(benchmark::State& st) {
  const BenchModel& b = GetModel(static_cast<int>(st.range(0)), static_cast<int>(st.range(1)));
  LwprWorkspace ws(*b.model);
  Eigen::VectorXd y(1), conf(1);
  const long n = b.stream.size();
  long i = 0;
  for (auto _ : st) {
    Predict(*b.model, &ws, b.stream.x.col(i), y, conf);
    benchmark::DoNotOptimize(y.data());
    benchmark::DoNotOptimize(conf.data());
    if (++i == n) i = 0;
  }
  st.SetItemsProcessed(st.iterations());
  st.counters["fields"] = b.model->n_rf(0);
}

BENCHMARK(BM_LwprUpdate)->ArgNames({"n_in", "fields"})->ArgsProduct({{2, 9, 21}, {10, 100, 1000}});
BENCHMARK(BM_LwprPredict)->ArgNames({"n_in", "fields"})->ArgsProduct({{2, 9, 21}, {10, 100, 1000}});

// ---------------------------------------------------------------------------------------------
// a SARCOS-like inverse-dynamics dataset from the simulated iiwa14

// SARCOS's sizes: 44,484 training and 4,449 test samples
constexpr long kIiwaTrain = 44484;
constexpr long kIiwaTest = 4449;

// Inputs (q, qd, qdd) (21) and the torques (7) of the iiwa14 (KDL inverse dynamics with joint
// friction, assets/robots/iiwa14.urdf) sampled at 100 Hz along one rich smooth trajectory: per
// joint a sum of four sinusoids of its own frequencies (0.05-0.5 Hz, none shared between joints,
// so the states fill the 21-D input space rather than a low-dimensional manifold), centred in
// the joint range, with amplitudes scaled to stay within 80 % of the position and velocity
// limits. Torques carry Gaussian sensor noise of 5 % of each joint's torque standard deviation
// (a noise floor of nMSE 0.0025 on noisy test targets). The samples are then split at
// random, as SARCOS is, into kIiwaTrain training and kIiwaTest test samples (train first).
// Everything is fixed by `seed`.
Dataset MakeIiwa21Data(std::uint64_t seed) {
  using Eigen::VectorXd;
  const sim::ArmModel arm =
      sim::LoadArmModel(std::string(build::SourceDir()) + "/assets/robots/iiwa14.urdf");
  sim::DynamicsData dyn(arm);
  constexpr int kJ = 7;
  constexpr int kH = 4;
  constexpr double kTwoPi = 6.283185307179586;
  const long n = kIiwaTrain + kIiwaTest;
  Rng traj(seed, "iiwa21_trajectory");
  double amp[kJ][kH], om[kJ][kH], ph[kJ][kH], mid[kJ];
  for (int j = 0; j < kJ; ++j) {
    const sim::JointModel& jm = arm.joints[static_cast<std::size_t>(j)];
    mid[j] = 0.5 * (jm.lower + jm.upper);
    double sum_a = 0.0, sum_aw = 0.0;
    for (int h = 0; h < kH; ++h) {
      amp[j][h] = traj.Uniform(0.2, 1.0);
      om[j][h] = kTwoPi * traj.Uniform(0.05, 0.5);
      ph[j][h] = traj.Uniform(0.0, kTwoPi);
      sum_a += amp[j][h];
      sum_aw += amp[j][h] * om[j][h];
    }
    const double scale =
        std::min(0.8 * 0.5 * (jm.upper - jm.lower) / sum_a, 0.8 * jm.velocity_limit / sum_aw);
    for (int h = 0; h < kH; ++h) amp[j][h] *= scale;
  }
  Rng noise(seed, "iiwa21_noise");
  Dataset all{Eigen::MatrixXd(3 * kJ, n), Eigen::MatrixXd(kJ, n)};
  VectorXd q(kJ), qd(kJ), qdd(kJ), tau(kJ);
  for (long k = 0; k < n; ++k) {
    const double t = 0.01 * static_cast<double>(k);
    for (int j = 0; j < kJ; ++j) {
      q(j) = mid[j];
      qd(j) = 0.0;
      qdd(j) = 0.0;
      for (int h = 0; h < kH; ++h) {
        const double arg = om[j][h] * t + ph[j][h];
        q(j) += amp[j][h] * std::sin(arg);
        qd(j) += amp[j][h] * om[j][h] * std::cos(arg);
        qdd(j) -= amp[j][h] * om[j][h] * om[j][h] * std::sin(arg);
      }
    }
    sim::InverseDynamics(arm, &dyn, q, qd, qdd, tau);
    all.x.block(0, k, kJ, 1) = q;
    all.x.block(kJ, k, kJ, 1) = qd;
    all.x.block(2 * kJ, k, kJ, 1) = qdd;
    all.y.col(k) = tau;
  }
  // torque sensor noise: 5 % of each joint's torque standard deviation over the trajectory
  const VectorXd tau_mean = all.y.rowwise().mean();
  const VectorXd tau_sd = (all.y.colwise() - tau_mean).cwiseAbs2().rowwise().mean().cwiseSqrt();
  for (long k = 0; k < n; ++k) {
    for (int j = 0; j < kJ; ++j) all.y(j, k) += 0.05 * tau_sd(j) * noise.Gaussian();
  }
  std::vector<long> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0L);
  Rng split(seed, "iiwa21_split");
  Shuffle(order.begin(), order.end(), &split);
  Dataset d{Eigen::MatrixXd(3 * kJ, n), Eigen::MatrixXd(kJ, n)};
  for (long k = 0; k < n; ++k) {
    d.x.col(k) = all.x.col(order[static_cast<std::size_t>(k)]);
    d.y.col(k) = all.y.col(order[static_cast<std::size_t>(k)]);
  }
  return d;
}

// ---------------------------------------------------------------------------------------------
// fixed workloads for valgrind --tool=callgrind --toggle-collect='*MeasuredUpdates*'

// the measured part: `n` updates cycling over `d`
[[gnu::noinline]] void MeasuredUpdates(const LwprConfig& cfg, LwprModel* model, LwprWorkspace* ws,
                                       const Dataset& d, long n) {
  for (long i = 0; i < n; ++i) {
    const long k = i % d.size();
    Update(cfg, model, ws, d.x.col(k), d.y.col(k));
  }
}

// --lwpr_callgrind=cross|arm21[:init_D[:n_out]]|iiwa21[:init_D[:n_out]] [--lwpr_scan_bound=0]
// [--lwpr_save=FILE] (the model after the measured updates, to compare builds bit for bit)
int RunCallgrindWorkload(const std::string& spec, bool scan_bound, const std::string& save) {
  const std::string problem = spec.substr(0, spec.find(':'));
  LwprConfig cfg;
  Dataset train, more, held_out;
  int epochs = 1;
  if (problem == "cross") {
    // the settings: 20 epochs of 500 points, then 2000 updates on the trained model
    cfg = DefaultLwprConfig(2, 1);
    cfg.init_alpha = Eigen::MatrixXd::Constant(2, 2, 250.0);
    cfg.w_gen = 0.2;
    cfg.diag_only = false;
    cfg.meta = true;
    cfg.meta_rate = 250.0;
    train = MakeCrossData(500, 0.1, 1);
    more = MakeCrossData(2000, 0.1, 2);
    epochs = 20;
  } else if (problem == "arm21") {
    // 44,484 samples once (SARCOS-sized), normalised inputs, diagonal D
    // arm21[:init_D[:n_out]]: n_out < 7 keeps the first n_out torques
    const std::size_t c1 = spec.find(':');
    const std::size_t c2 = c1 == std::string::npos ? c1 : spec.find(':', c1 + 1);
    const double d0 = c1 == std::string::npos ? 0.05 : std::stod(spec.substr(c1 + 1, c2 - c1 - 1));
    const int n_out = c2 == std::string::npos ? 7 : std::stoi(spec.substr(c2 + 1));
    train = MakeArm21Data(44484, 0.05, 1);
    more = MakeArm21Data(2000, 0.05, 2);
    train.y = Eigen::MatrixXd(train.y.topRows(n_out));
    more.y = Eigen::MatrixXd(more.y.topRows(n_out));
    cfg = DefaultLwprConfig(21, n_out);
    cfg.init_D = d0 * Eigen::MatrixXd::Identity(21, 21);
    const Eigen::VectorXd mean = train.x.rowwise().mean();
    cfg.norm_in = (train.x.colwise() - mean).cwiseAbs2().rowwise().mean().cwiseSqrt();
    const Eigen::VectorXd ymean = train.y.rowwise().mean();
    cfg.norm_out = (train.y.colwise() - ymean).cwiseAbs2().rowwise().mean().cwiseSqrt();
  } else if (problem == "iiwa21") {
    // the simulated iiwa14, SARCOS-sized: 44,484 training samples once (shuffled), normalised
    // inputs, diagonal D; the measured updates are a second pass over the first 2000 of them.
    // iiwa21[:init_D[:n_out]]: n_out < 7 keeps the first n_out torques
    const std::size_t c1 = spec.find(':');
    const std::size_t c2 = c1 == std::string::npos ? c1 : spec.find(':', c1 + 1);
    const double d0 = c1 == std::string::npos ? 0.05 : std::stod(spec.substr(c1 + 1, c2 - c1 - 1));
    const int n_out = c2 == std::string::npos ? 7 : std::stoi(spec.substr(c2 + 1));
    const Dataset all = MakeIiwa21Data(1);
    train = Dataset{all.x.leftCols(kIiwaTrain), all.y.topLeftCorner(n_out, kIiwaTrain)};
    more = Dataset{all.x.leftCols(2000), all.y.topLeftCorner(n_out, 2000)};
    held_out = Dataset{all.x.rightCols(kIiwaTest), all.y.topRightCorner(n_out, kIiwaTest)};
    cfg = DefaultLwprConfig(21, n_out);
    cfg.init_D = d0 * Eigen::MatrixXd::Identity(21, 21);
    const Eigen::VectorXd mean = train.x.rowwise().mean();
    cfg.norm_in = (train.x.colwise() - mean).cwiseAbs2().rowwise().mean().cwiseSqrt();
    const Eigen::VectorXd ymean = train.y.rowwise().mean();
    cfg.norm_out = (train.y.colwise() - ymean).cwiseAbs2().rowwise().mean().cwiseSqrt();
  } else {
    std::fprintf(stderr,
                 "unknown workload '%s' (cross, arm21[:init_D[:n_out]], iiwa21[:init_D[:n_out]])\n",
                 spec.c_str());
    return 2;
  }
  cfg.scan_bound = scan_bound;
  ValidateLwprConfig(cfg);
  LwprModel model(cfg);
  LwprWorkspace ws(model);
  std::vector<long> order(static_cast<std::size_t>(train.size()));
  std::iota(order.begin(), order.end(), 0L);
  Rng rng(1, "order");
  for (int e = 0; e < epochs; ++e) {
    Shuffle(order.begin(), order.end(), &rng);
    for (long i : order) Update(cfg, &model, &ws, train.x.col(i), train.y.col(i));
  }
  std::vector<int> fields_before;
  for (int o = 0; o < model.n_out(); ++o) fields_before.push_back(model.n_rf(o));
  const auto t0 = std::chrono::steady_clock::now();
  // under valgrind --instr-atstart=no only the measured updates are instrumented (training the
  // larger models with instrumentation would take tens of minutes); without valgrind a no-op
  CALLGRIND_START_INSTRUMENTATION;
  MeasuredUpdates(cfg, &model, &ws, more, 2000);
  CALLGRIND_STOP_INSTRUMENTATION;
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%s scan_bound=%d: 2000 updates, %.3f us/update, fields before/after", spec.c_str(),
              scan_bound ? 1 : 0, 1e6 * s / 2000.0);
  for (int o = 0; o < model.n_out(); ++o)
    std::printf(" %d/%d", fields_before[static_cast<std::size_t>(o)], model.n_rf(o));
  // accuracy after the measured updates
  Dataset test = problem == "cross"    ? MakeCrossGrid()
                 : problem == "iiwa21" ? held_out
                                       : MakeArm21Data(2000, 0.0, 3);
  test.y = Eigen::MatrixXd(test.y.topRows(model.n_out()));
  Eigen::VectorXd yp(model.n_out()), se = Eigen::VectorXd::Zero(model.n_out());
  for (long i = 0; i < test.size(); ++i) {
    Predict(model, &ws, test.x.col(i), yp);
    se += (yp - test.y.col(i)).cwiseAbs2();
  }
  const Eigen::VectorXd mean = test.y.rowwise().mean();
  const Eigen::VectorXd var = (test.y.colwise() - mean).cwiseAbs2().rowwise().mean();
  // how many fields pass the cutoff for a sample (the last output's scan, at predict time)
  double active = 0.0;
  for (long i = 0; i < more.size(); ++i) {
    Predict(model, &ws, more.x.col(i), yp);
    active += static_cast<double>(ws.active.size());
  }
  std::printf("; active fields/sample (last output) %.1f",
              active / static_cast<double>(more.size()));
  std::printf("; test nMSE");
  for (int o = 0; o < model.n_out(); ++o)
    std::printf(" %.4f", se(o) / static_cast<double>(test.size()) / var(o));
  std::printf("\n");
  if (!save.empty()) SaveLwprModel(model, save);
  return 0;
}

}  // namespace
}  // namespace adb::learn

int main(int argc, char** argv) {
  std::string workload, save;
  bool scan_bound = true;
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (std::strncmp(argv[i], "--lwpr_callgrind=", 17) == 0) {
      workload = argv[i] + 17;
    } else if (std::strncmp(argv[i], "--lwpr_save=", 12) == 0) {
      save = argv[i] + 12;
    } else if (std::strcmp(argv[i], "--lwpr_scan_bound=0") == 0) {
      scan_bound = false;
    } else {
      rest.push_back(argv[i]);
    }
  }
  if (!workload.empty()) return adb::learn::RunCallgrindWorkload(workload, scan_bound, save);
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());
  if (benchmark::ReportUnrecognizedArguments(n, rest.data())) return 1;
  adb::learn::AddContext();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
