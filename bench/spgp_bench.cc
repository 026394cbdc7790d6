// Microbenchmarks of the sparse GP (SPGP / FITC): training time and prediction time (mean, and
// mean with standard deviation) against the number of pseudo-inputs M and the input dimension
// (3: a one-joint arm-like problem; 21: the seven-joint one, q, qd, qdd), one output.

#include <benchmark/benchmark.h>

#include <chrono>
#include <map>
#include <memory>
#include <tuple>
#include <utility>

#include "common/build_info.h"
#include "learn/spgp.h"
#include "learn/synthetic.h"

namespace adb::learn {
namespace {

// n samples of the arm-like problem with n_in = 3 joints' worth of inputs, first output only
Dataset MakeData(int n_in, long n, std::uint64_t seed) {
  const Dataset d = MakeArmLikeData(n_in / 3, n, 0.05, seed);
  return Dataset{d.x, d.y.topRows(1)};
}

// a fixed amount of optimisation: `iterations` L-BFGS iterations, no early stop
SpgpConfig BenchConfig(int m, int iterations) {
  SpgpConfig c;
  c.pseudo_inputs = m;
  c.iterations = iterations;
  c.gradient_tolerance = 0.0;
  return c;
}

double Nmse(const SpgpModel& model, const Dataset& test) {
  SpgpWorkspace ws(model);
  Eigen::VectorXd mean(1);
  double se = 0.0;
  for (long i = 0; i < test.size(); ++i) {
    Predict(model, &ws, test.x.col(i), mean);
    se += (mean - test.y.col(i)).squaredNorm();
  }
  const double var = (test.y.array() - test.y.mean()).square().mean();
  return se / static_cast<double>(test.size()) / var;
}

void AddContext() {
#ifdef ADB_GIT_SHA
  benchmark::AddCustomContext("git_sha", ADB_GIT_SHA);
#endif
  benchmark::AddCustomContext("build_type", std::string(build::BuildType()));
}

constexpr int kTrainIterations = 20;

// TrainSpgp with 20 L-BFGS iterations on N samples; counters: evaluations of the likelihood
// and its gradient, time per evaluation, test nMSE of the last model on 1000 fresh samples
void BM_SpgpTrain(benchmark::State& st) {
  const int n_in = static_cast<int>(st.range(0));
  const int m = static_cast<int>(st.range(1));
  const long n = st.range(2);
  const Dataset train = MakeData(n_in, n, 1);
  const SpgpConfig config = BenchConfig(m, kTrainIterations);
  std::unique_ptr<SpgpModel> model;
  double seconds = 0.0;
  long evaluations = 0;
  for (auto _ : st) {
    const auto t0 = std::chrono::steady_clock::now();
    model = std::make_unique<SpgpModel>(TrainSpgp(config, train.x, train.y));
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    evaluations += model->out[0].fit.evaluations;
    benchmark::DoNotOptimize(model->out[0].alpha.data());
  }
  st.counters["evaluations"] = static_cast<double>(model->out[0].fit.evaluations);
  st.counters["iterations"] = static_cast<double>(model->out[0].fit.iterations);
  st.counters["ms_per_eval"] = 1e3 * seconds / static_cast<double>(evaluations);
  st.counters["nmse"] = Nmse(*model, MakeData(n_in, 1000, 2));
}

// a model per (n_in, M), trained once with a few iterations (prediction cost does not depend on
// how well it is trained)
const SpgpModel& GetModel(int n_in, int m) {
  static std::map<std::pair<int, int>, SpgpModel> cache;
  auto it = cache.find({n_in, m});
  if (it != cache.end()) return it->second;
  const Dataset train = MakeData(n_in, 1000, 1);
  return cache.emplace(std::make_pair(n_in, m), TrainSpgp(BenchConfig(m, 3), train.x, train.y))
      .first->second;
}

void BM_SpgpPredictMean(benchmark::State& st) {
  const SpgpModel& model = GetModel(static_cast<int>(st.range(0)), static_cast<int>(st.range(1)));
  const Dataset stream = MakeData(model.n_in, 4096, 3);
  SpgpWorkspace ws(model);
  Eigen::VectorXd mean(1);
  long i = 0;
  for (auto _ : st) {
    Predict(model, &ws, stream.x.col(i), mean);
    benchmark::DoNotOptimize(mean.data());
    if (++i == stream.size()) i = 0;
  }
  st.SetItemsProcessed(st.iterations());
}

void BM_SpgpPredictMeanStddev(benchmark::State& st) {
  const SpgpModel& model = GetModel(static_cast<int>(st.range(0)), static_cast<int>(st.range(1)));
  const Dataset stream = MakeData(model.n_in, 4096, 3);
  SpgpWorkspace ws(model);
  Eigen::VectorXd mean(1), stddev(1);
  long i = 0;
  for (auto _ : st) {
    Predict(model, &ws, stream.x.col(i), mean, stddev);
    benchmark::DoNotOptimize(mean.data());
    benchmark::DoNotOptimize(stddev.data());
    if (++i == stream.size()) i = 0;
  }
  st.SetItemsProcessed(st.iterations());
}

BENCHMARK(BM_SpgpTrain)
    ->ArgNames({"n_in", "M", "N"})
    ->ArgsProduct({{3, 21}, {20, 50, 100, 200}, {1000}})
    ->Args({21, 100, 500})
    ->Args({21, 100, 2000})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SpgpPredictMean)->ArgNames({"n_in", "M"})->ArgsProduct({{3, 21}, {20, 50, 100, 200}});
BENCHMARK(BM_SpgpPredictMeanStddev)
    ->ArgNames({"n_in", "M"})
    ->ArgsProduct({{3, 21}, {20, 50, 100, 200}});

}  // namespace
}  // namespace adb::learn

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  adb::learn::AddContext();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
