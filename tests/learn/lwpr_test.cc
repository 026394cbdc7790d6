// Tests for learn/lwpr.cc.

#include "learn/lwpr.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numeric>
#include <vector>

#include "common/rng.h"
#include "learn/synthetic.h"

namespace adb::learn {
namespace {

// trains `epochs` passes over `d` in a seeded shuffled order
void Train(const LwprConfig& cfg, LwprModel* model, const Dataset& d, int epochs,
           std::uint64_t seed) {
  LwprWorkspace ws(*model);
  std::vector<long> order(static_cast<std::size_t>(d.size()));
  std::iota(order.begin(), order.end(), 0L);
  Rng rng(seed, "order");
  for (int e = 0; e < epochs; ++e) {
    std::shuffle(order.begin(), order.end(), rng.engine());
    for (long i : order) Update(cfg, model, &ws, d.x.col(i), d.y.col(i));
  }
}

// nMSE per output: MSE over the variance of the targets
Eigen::VectorXd Nmse(const LwprModel& model, const Dataset& d) {
  LwprWorkspace ws(model);
  Eigen::VectorXd yp(model.n_out());
  Eigen::VectorXd se = Eigen::VectorXd::Zero(model.n_out());
  for (long i = 0; i < d.size(); ++i) {
    Predict(model, &ws, d.x.col(i), yp);
    se += (yp - d.y.col(i)).cwiseAbs2();
  }
  const Eigen::VectorXd mean = d.y.rowwise().mean();
  const Eigen::VectorXd var = (d.y.colwise() - mean).cwiseAbs2().rowwise().mean();
  return (se / static_cast<double>(d.size())).cwiseQuotient(var);
}

// the cross settings: init_D = 25 I, init_alpha = 250, w_gen = 0.2, full D, meta
LwprConfig CrossConfig() {
  LwprConfig c = DefaultLwprConfig(2, 1);
  c.init_D = 25.0 * Eigen::MatrixXd::Identity(2, 2);
  c.init_alpha = Eigen::MatrixXd::Constant(2, 2, 250.0);
  c.w_gen = 0.2;
  c.diag_only = false;
  c.meta = true;
  c.meta_rate = 250.0;
  ValidateLwprConfig(c);
  return c;
}

TEST(LwprTest, FitsSine) {
  LwprConfig cfg = DefaultLwprConfig(1, 1);
  cfg.init_D(0, 0) = 20.0;
  LwprModel model(cfg);
  Dataset d{Eigen::MatrixXd(1, 400), Eigen::MatrixXd(1, 400)};
  Rng rng(3, "sin");
  for (long i = 0; i < d.size(); ++i) {
    d.x(0, i) = rng.Uniform(-3.0, 3.0);
    d.y(0, i) = std::sin(d.x(0, i)) + 0.05 * rng.Gaussian();
  }
  Train(cfg, &model, d, 20, 1);
  Dataset test{Eigen::MatrixXd(1, 201), Eigen::MatrixXd(1, 201)};
  for (long i = 0; i < test.size(); ++i) {
    test.x(0, i) = -2.9 + 5.8 * static_cast<double>(i) / 200.0;
    test.y(0, i) = std::sin(test.x(0, i));
  }
  const double nmse = Nmse(model, test)(0);
  std::printf("sin: nMSE %.5f with %d fields\n", nmse, model.n_rf(0));
  EXPECT_LT(nmse, 0.01);
}

TEST(LwprTest, FitsCrossLikeTheReference) {
  const LwprConfig cfg = CrossConfig();
  const Dataset grid = MakeCrossGrid();
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    LwprModel model(cfg);
    const Dataset d = MakeCrossData(500, 0.1, seed);
    Train(cfg, &model, d, 20, seed);
    const double nmse = Nmse(model, grid)(0);
    std::printf("cross seed %d: nMSE %.4f with %d fields\n", static_cast<int>(seed), nmse,
                model.n_rf(0));
    EXPECT_LE(nmse, 0.05);
  }
}

}  // namespace
}  // namespace adb::learn
