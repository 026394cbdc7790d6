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

#include "common/rng.h"
#include "learn/lwpr.h"
#include "learn/synthetic.h"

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
  const double d0 = n_in == 2 ? 3.0 * fields
                    : fields <= 10 ? 0.5
                    : fields <= 100 ? 4.0
                    : n_in == 9 ? 150.0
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
  benchmark::AddCustomContext("build_type", ADB_BUILD_TYPE);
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

BENCHMARK(BM_LwprUpdate)
    ->ArgNames({"n_in", "fields"})
    ->ArgsProduct({{2, 9, 21}, {10, 100, 1000}});
BENCHMARK(BM_LwprPredict)
    ->ArgNames({"n_in", "fields"})
    ->ArgsProduct({{2, 9, 21}, {10, 100, 1000}});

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

// --lwpr_callgrind=cross|arm21[:init_D[:n_out]] [--lwpr_scan_bound=0]
int RunCallgrindWorkload(const std::string& spec, bool scan_bound) {
  const std::string problem = spec.substr(0, spec.find(':'));
  LwprConfig cfg;
  Dataset train, more;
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
  } else {
    std::fprintf(stderr, "unknown workload '%s' (cross, arm21[:init_D])\n", spec.c_str());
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
    std::shuffle(order.begin(), order.end(), rng.engine());
    for (long i : order) Update(cfg, &model, &ws, train.x.col(i), train.y.col(i));
  }
  std::vector<int> fields_before;
  for (int o = 0; o < model.n_out(); ++o) fields_before.push_back(model.n_rf(o));
  const auto t0 = std::chrono::steady_clock::now();
  MeasuredUpdates(cfg, &model, &ws, more, 2000);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%s scan_bound=%d: 2000 updates, %.3f us/update, fields before/after", spec.c_str(),
              scan_bound ? 1 : 0, 1e6 * s / 2000.0);
  for (int o = 0; o < model.n_out(); ++o) std::printf(" %d/%d", fields_before[static_cast<std::size_t>(o)], model.n_rf(o));
  // accuracy after the measured updates
  Dataset test = problem == "cross" ? MakeCrossGrid() : MakeArm21Data(2000, 0.0, 3);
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
  std::printf("; active fields/sample (last output) %.1f", active / static_cast<double>(more.size()));
  std::printf("; test nMSE");
  for (int o = 0; o < model.n_out(); ++o) std::printf(" %.4f", se(o) / static_cast<double>(test.size()) / var(o));
  std::printf("\n");
  return 0;
}

}  // namespace
}  // namespace adb::learn

int main(int argc, char** argv) {
  std::string workload;
  bool scan_bound = true;
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (std::strncmp(argv[i], "--lwpr_callgrind=", 17) == 0) {
      workload = argv[i] + 17;
    } else if (std::strcmp(argv[i], "--lwpr_scan_bound=0") == 0) {
      scan_bound = false;
    } else {
      rest.push_back(argv[i]);
    }
  }
  if (!workload.empty()) return adb::learn::RunCallgrindWorkload(workload, scan_bound);
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());
  if (benchmark::ReportUnrecognizedArguments(n, rest.data())) return 1;
  adb::learn::AddContext();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
