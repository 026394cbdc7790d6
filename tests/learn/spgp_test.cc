// Tests for learn/spgp.cc and learn/spgp_config.cc.

#include "learn/spgp.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <cmath>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/config_error.h"
#include "common/rng.h"
#include "learn/alloc_counter.h"
#include "learn/synthetic.h"

namespace adb::learn {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// n samples of sin(3 x) + N(0, noise²) with x uniform in [-2, 2]
Dataset MakeSinData(long n, double noise, std::uint64_t seed) {
  Rng rng(seed, "sin");
  Dataset d;
  d.x.resize(1, n);
  d.y.resize(1, n);
  for (long i = 0; i < n; ++i) {
    d.x(0, i) = rng.Uniform(-2.0, 2.0);
    d.y(0, i) = std::sin(3.0 * d.x(0, i)) + noise * rng.Gaussian();
  }
  return d;
}

// a smooth 2-D function with noise: sin(2 x1) + 0.5 cos(3 x2) + x1 x2 / 4 on [-1.5, 1.5]²
Dataset MakeSmooth2dData(long n, double noise, std::uint64_t seed) {
  Rng rng(seed, "smooth2d");
  Dataset d;
  d.x.resize(2, n);
  d.y.resize(1, n);
  for (long i = 0; i < n; ++i) {
    const double a = rng.Uniform(-1.5, 1.5), b = rng.Uniform(-1.5, 1.5);
    d.x(0, i) = a;
    d.x(1, i) = b;
    d.y(0, i) = std::sin(2.0 * a) + 0.5 * std::cos(3.0 * b) + 0.25 * a * b + noise * rng.Gaussian();
  }
  return d;
}

SpgpConfig SmallConfig(int m, int iterations) {
  SpgpConfig c;
  c.pseudo_inputs = m;
  c.iterations = iterations;
  return c;
}

// test nMSE of the model's mean against noiseless targets
double Nmse(const SpgpModel& model, const Dataset& test) {
  SpgpWorkspace ws(model);
  VectorXd mean(model.n_out);
  double se = 0.0;
  for (long i = 0; i < test.size(); ++i) {
    Predict(model, &ws, test.x.col(i), mean);
    se += (mean - test.y.col(i)).squaredNorm();
  }
  const double var = (test.y.array() - test.y.mean()).square().mean();
  return se / static_cast<double>(test.size()) / var;
}

// ARD squared-exponential kernel between the columns of a and b, dense
MatrixXd DenseKernel(const MatrixXd& a, const MatrixXd& b, const VectorXd& ell, double sf2) {
  MatrixXd k(a.cols(), b.cols());
  for (Eigen::Index i = 0; i < a.cols(); ++i) {
    for (Eigen::Index j = 0; j < b.cols(); ++j) {
      k(i, j) = sf2 * std::exp(-0.5 * (a.col(i) - b.col(j)).cwiseQuotient(ell).squaredNorm());
    }
  }
  return k;
}

TEST(SpgpTest, PseudoInputsAtTheTrainingPointsGiveTheFullGp) {
  // M = N, no optimisation, no jitter: FITC's Q equals K and Λ equals σ_n² I
  const Dataset train = MakeSmooth2dData(20, 0.1, 1);
  SpgpConfig cfg = SmallConfig(20, 0);
  cfg.jitter = 0.0;
  cfg.init_length_scale = 0.6;
  cfg.init_signal_variance = 1.3;
  cfg.init_noise_variance = 0.05;
  const SpgpModel model = TrainSpgp(cfg, train.x, train.y);
  // the normalisation is each row's mean and population standard deviation
  const VectorXd mx = train.x.rowwise().mean();
  const VectorXd sx = (train.x.colwise() - mx).cwiseAbs2().rowwise().mean().cwiseSqrt();
  const double my = train.y.mean();
  const double sy = std::sqrt((train.y.array() - my).square().mean());
  EXPECT_LT((model.x_mean - mx).norm(), 1e-14);
  EXPECT_LT((model.x_std - sx).norm(), 1e-14);
  EXPECT_NEAR(model.y_mean(0), my, 1e-14);
  EXPECT_NEAR(model.y_std(0), sy, 1e-14);
  // the dense GP in normalised units
  const MatrixXd xn = (train.x.colwise() - mx).array().colwise() / sx.array();
  const VectorXd yn = ((train.y.row(0).transpose().array() - my) / sy).matrix();
  const VectorXd ell = VectorXd::Constant(2, 0.6);
  const MatrixXd k = DenseKernel(xn, xn, ell, 1.3);
  const Eigen::JacobiSVD<MatrixXd> svd(k);
  const double cond = svd.singularValues()(0) / svd.singularValues()(19);
  ASSERT_LT(cond, 1e6) << "the comparison needs a well-conditioned K";
  const MatrixXd c = k + 0.05 * MatrixXd::Identity(20, 20);
  const Eigen::LLT<MatrixXd> llt(c);
  const VectorXd alpha = llt.solve(yn);
  // the log marginal likelihood matches too
  const double nlml = 0.5 * yn.dot(alpha) + llt.matrixLLT().diagonal().array().log().sum() +
                      10.0 * std::log(2.0 * M_PI);
  EXPECT_NEAR(model.out[0].fit.log_marginal_likelihood, -nlml - 20.0 * std::log(sy), 1e-8);
  // predictions at points between and beyond the training data
  const Dataset test = MakeSmooth2dData(30, 0.0, 2);
  SpgpWorkspace ws(model);
  VectorXd mean(1), sd(1), mean_only(1);
  for (long i = 0; i < test.size(); ++i) {
    const VectorXd xs = (test.x.col(i) - mx).cwiseQuotient(sx);
    const VectorXd ks = DenseKernel(xn, xs, ell, 1.3);
    const double mu = my + sy * ks.dot(alpha);
    const double var = sy * sy * (1.3 - ks.dot(llt.solve(ks)) + 0.05);
    Predict(model, &ws, test.x.col(i), mean, sd);
    Predict(model, &ws, test.x.col(i), mean_only);
    EXPECT_NEAR(mean(0), mu, 1e-8) << "sample " << i;
    EXPECT_NEAR(sd(0), std::sqrt(var), 1e-8) << "sample " << i;
    EXPECT_EQ(mean_only(0), mean(0));
  }
}

// checks the analytic gradient of −log p against central differences, entry by entry
void ExpectGradientMatchesFiniteDifferences(const SpgpHyperparameters& h, const MatrixXd& x,
                                            const VectorXd& y, double jitter) {
  SpgpHyperparameters g;
  SpgpNegLogMarginalLikelihood(h, x, y, jitter, &g);
  const double step = 1e-5;
  double worst = 0.0;
  // central difference of entry `p` of a copy of h
  const auto check = [&](const char* name, int index, double analytic, auto&& entry) {
    SpgpHyperparameters hp = h, hm = h;
    entry(hp) += step;
    entry(hm) -= step;
    const double fd = (SpgpNegLogMarginalLikelihood(hp, x, y, jitter) -
                       SpgpNegLogMarginalLikelihood(hm, x, y, jitter)) /
                      (2.0 * step);
    const double err = std::abs(analytic - fd) / std::max(1.0, std::abs(fd));
    worst = std::max(worst, err);
    EXPECT_LT(err, 1e-7) << name << "[" << index << "]: analytic " << analytic << ", fd " << fd;
  };
  for (int j = 0; j < h.n_in(); ++j) {
    check("log_length_scale", j, g.log_length_scale(j),
          [j](SpgpHyperparameters& p) -> double& { return p.log_length_scale(j); });
  }
  check("log_signal_variance", 0, g.log_signal_variance,
        [](SpgpHyperparameters& p) -> double& { return p.log_signal_variance; });
  check("log_noise_variance", 0, g.log_noise_variance,
        [](SpgpHyperparameters& p) -> double& { return p.log_noise_variance; });
  for (Eigen::Index i = 0; i < h.pseudo_inputs.size(); ++i) {
    check("pseudo_inputs", static_cast<int>(i), g.pseudo_inputs.reshaped()(i),
          [i](SpgpHyperparameters& p) -> double& { return p.pseudo_inputs.reshaped()(i); });
  }
  ::testing::Test::RecordProperty("worst_relative_error", std::to_string(worst));
}

TEST(SpgpTest, AnalyticGradientMatchesCentralDifferences) {
  // three inputs with different length scales, pseudo-inputs off the data, jitter on
  const Dataset d = MakeArmLikeData(1, 40, 0.05, 3);
  Rng rng(4, "pseudo");
  SpgpHyperparameters h;
  h.log_length_scale = VectorXd(3);
  h.log_length_scale << std::log(0.7), std::log(1.3), std::log(2.0);
  h.log_signal_variance = std::log(1.5);
  h.log_noise_variance = std::log(0.05);
  h.pseudo_inputs.resize(3, 7);
  for (Eigen::Index i = 0; i < h.pseudo_inputs.size(); ++i) {
    h.pseudo_inputs.reshaped()(i) = rng.Gaussian();
  }
  const MatrixXd xn =
      (d.x.colwise() - d.x.rowwise().mean()).array().colwise() /
      (d.x.colwise() - d.x.rowwise().mean()).cwiseAbs2().rowwise().mean().cwiseSqrt().array();
  const VectorXd y = d.y.row(0).transpose();
  ExpectGradientMatchesFiniteDifferences(h, xn, y, 1e-6);
  // the 1-D case, no jitter, a large noise
  const Dataset s = MakeSinData(25, 0.2, 5);
  SpgpHyperparameters h1;
  h1.log_length_scale = VectorXd::Constant(1, std::log(0.4));
  h1.log_signal_variance = std::log(0.8);
  h1.log_noise_variance = std::log(0.3);
  h1.pseudo_inputs = MatrixXd(1, 4);
  h1.pseudo_inputs << -1.5, -0.2, 0.4, 1.7;
  ExpectGradientMatchesFiniteDifferences(h1, s.x, s.y.row(0).transpose(), 0.0);
}

TEST(SpgpTest, OptimisationRaisesTheMarginalLikelihood) {
  const Dataset d = MakeSinData(80, 0.1, 6);
  const SpgpModel model = TrainSpgp(SmallConfig(8, 60), d.x, d.y);
  const SpgpFitInfo& fit = model.out[0].fit;
  EXPECT_GT(fit.iterations, 0);
  EXPECT_GT(fit.evaluations, fit.iterations);
  EXPECT_GT(fit.log_marginal_likelihood, fit.initial_log_marginal_likelihood + 10.0)
      << fit.initial_log_marginal_likelihood << " -> " << fit.log_marginal_likelihood << " ("
      << fit.stop << ")";
  // the reported likelihood is the model's: −log p of the normalised data minus N log s_y
  const MatrixXd xn = (d.x.array() - model.x_mean(0)) / model.x_std(0);
  const VectorXd yn =
      ((d.y.row(0).transpose().array() - model.y_mean(0)) / model.y_std(0)).matrix();
  const double nlml = SpgpNegLogMarginalLikelihood(model.out[0].hyper, xn, yn, model.config.jitter);
  EXPECT_NEAR(fit.log_marginal_likelihood, -nlml - 80.0 * std::log(model.y_std(0)), 1e-9);
  // more iterations do not lower it (L-BFGS keeps the best point it has seen)
  const SpgpModel longer = TrainSpgp(SmallConfig(8, 120), d.x, d.y);
  EXPECT_GE(longer.out[0].fit.log_marginal_likelihood, fit.log_marginal_likelihood);
}

TEST(SpgpTest, AccuracyImprovesWithMorePseudoInputs) {
  const Dataset train = MakeSinData(200, 0.1, 7);
  const Dataset test = MakeSinData(300, 0.0, 8);
  std::vector<double> nmse;
  for (int m : {2, 5, 20}) {
    nmse.push_back(Nmse(TrainSpgp(SmallConfig(m, 100), train.x, train.y), test));
  }
  EXPECT_LT(nmse[1], nmse[0]);
  EXPECT_LT(nmse[2], nmse[1]);
  EXPECT_LT(nmse[2], 0.01);
  EXPECT_GT(nmse[0], 0.1) << "two pseudo-inputs should not fit three periods";
  RecordProperty("nmse", std::to_string(nmse[0]) + " " + std::to_string(nmse[1]) + " " +
                             std::to_string(nmse[2]));
}

TEST(SpgpTest, KmeansInitialisationFitsTooAnd2dWorks) {
  const Dataset train = MakeSmooth2dData(300, 0.05, 9);
  const Dataset test = MakeSmooth2dData(200, 0.0, 10);
  SpgpConfig cfg = SmallConfig(25, 80);
  cfg.init = SpgpInit::kKmeans;
  const SpgpModel model = TrainSpgp(cfg, train.x, train.y);
  EXPECT_LT(Nmse(model, test), 0.01);
  // the ±2σ band covers most held-out noisy targets (FITC is somewhat overconfident: it
  // learns a smaller noise than the truth, 0.013 against 0.05 here; measured 358 of 400)
  const Dataset noisy = MakeSmooth2dData(400, 0.05, 11);
  SpgpWorkspace ws(model);
  VectorXd mean(1), sd(1);
  int inside = 0;
  for (long i = 0; i < noisy.size(); ++i) {
    Predict(model, &ws, noisy.x.col(i), mean, sd);
    inside += std::abs(mean(0) - noisy.y(0, i)) <= 2.0 * sd(0) ? 1 : 0;
  }
  EXPECT_GT(inside, 0.85 * 400);
  EXPECT_LE(inside, 400);
}

TEST(SpgpTest, SameDataAndSeedGiveIdenticalPredictions) {
  const Dataset train = MakeArmLikeData(2, 150, 0.05, 12);
  for (SpgpInit init : {SpgpInit::kRandom, SpgpInit::kKmeans}) {
    SpgpConfig cfg = SmallConfig(10, 20);
    cfg.init = init;
    cfg.seed = 3;
    const SpgpModel a = TrainSpgp(cfg, train.x, train.y);
    const SpgpModel b = TrainSpgp(cfg, train.x, train.y);
    cfg.seed = 4;
    const SpgpModel c = TrainSpgp(cfg, train.x, train.y);
    SpgpWorkspace wa(a), wb(b);
    VectorXd ma(2), sa(2), mb(2), sb(2);
    for (long i = 0; i < 50; ++i) {
      Predict(a, &wa, train.x.col(i), ma, sa);
      Predict(b, &wb, train.x.col(i), mb, sb);
      ASSERT_TRUE((ma.array() == mb.array()).all() && (sa.array() == sb.array()).all());
    }
    EXPECT_TRUE(
        (a.out[1].hyper.pseudo_inputs.array() == b.out[1].hyper.pseudo_inputs.array()).all());
    EXPECT_FALSE(
        (a.out[0].hyper.pseudo_inputs.array() == c.out[0].hyper.pseudo_inputs.array()).all());
  }
}

TEST(SpgpTest, OutputsAreIndependentGps) {
  // output 0 of a two-output model is the one-output model of that output, bit for bit
  const Dataset train = MakeArmLikeData(2, 120, 0.05, 13);
  const SpgpConfig cfg = SmallConfig(8, 15);
  const SpgpModel both = TrainSpgp(cfg, train.x, train.y);
  const MatrixXd y0 = train.y.topRows(1);
  const SpgpModel first = TrainSpgp(cfg, train.x, y0);
  SpgpWorkspace wb(both), wf(first);
  VectorXd mb(2), mf(1);
  for (long i = 0; i < 20; ++i) {
    Predict(both, &wb, train.x.col(i), mb);
    Predict(first, &wf, train.x.col(i), mf);
    EXPECT_EQ(mb(0), mf(0));
  }
  // each output has its own hyperparameters and pseudo-inputs
  EXPECT_NE(both.out[0].hyper.log_length_scale, both.out[1].hyper.log_length_scale);
  EXPECT_NE(both.out[0].hyper.pseudo_inputs, both.out[1].hyper.pseudo_inputs);
}

// the message of the exception `f` throws, checking its type
template <typename E, typename F>
std::string MessageOf(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("wrong exception type: ") + e.what();
  }
  return "no exception";
}

TEST(SpgpConfigTest, ParsesDefaultsAndRoundTrips) {
  const SpgpConfig d = ParseSpgpConfig(nlohmann::json::object());
  EXPECT_EQ(d.pseudo_inputs, 100);
  EXPECT_EQ(d.iterations, 200);
  EXPECT_EQ(d.seed, 0u);
  EXPECT_EQ(d.init, SpgpInit::kRandom);
  EXPECT_EQ(d.jitter, 1e-6);
  EXPECT_FALSE(d.init_length_scale.has_value());
  const SpgpConfig c = ParseSpgpConfig(nlohmann::json::parse(
      R"({"pseudo_inputs": 7, "iterations": 0, "seed": 12345678901, "init": "kmeans",
          "jitter": 0, "init_length_scale": 0.5, "init_signal_variance": 2,
          "init_noise_variance": 0.01, "gradient_tolerance": 1e-7,
          "learn_pseudo_inputs": false, "kmeans_iterations": 3})"));
  EXPECT_EQ(c.pseudo_inputs, 7);
  EXPECT_EQ(c.seed, 12345678901u);
  EXPECT_EQ(c.init, SpgpInit::kKmeans);
  EXPECT_EQ(*c.init_length_scale, 0.5);
  EXPECT_FALSE(c.learn_pseudo_inputs);
  EXPECT_EQ(SpgpConfigToJson(ParseSpgpConfig(SpgpConfigToJson(c))), SpgpConfigToJson(c));
  EXPECT_EQ(SpgpConfigToJson(d)["init_length_scale"], "auto");
}

TEST(SpgpConfigTest, BadConfigsNameFileAndField) {
  const auto error = [](const char* text) {
    return MessageOf<ConfigError>(
        [&] { ParseSpgpConfig(nlohmann::json::parse(text), "spgp.json", "spgp"); });
  };
  EXPECT_NE(error(R"({"pseudo_input": 5})").find("spgp.json: spgp.pseudo_input: unknown key"),
            std::string::npos);
  EXPECT_NE(error(R"({"pseudo_inputs": 0})").find("spgp.pseudo_inputs: must be >= 1, got 0"),
            std::string::npos);
  EXPECT_NE(error(R"({"pseudo_inputs": -3})").find("spgp.pseudo_inputs"), std::string::npos);
  EXPECT_NE(error(R"({"pseudo_inputs": 2.5})").find("must be an integer"), std::string::npos);
  EXPECT_NE(error(R"({"jitter": -1e-6})").find("spgp.jitter: must be >= 0"), std::string::npos);
  EXPECT_NE(error(R"({"init": "grid"})").find(R"(spgp.init: must be "random" or "kmeans")"),
            std::string::npos);
  EXPECT_NE(error(R"({"iterations": -1})").find("spgp.iterations"), std::string::npos);
  EXPECT_NE(error(R"({"seed": -1})").find("spgp.seed"), std::string::npos);
  EXPECT_NE(error(R"({"init_noise_variance": 0})").find("spgp.init_noise_variance: must be > 0"),
            std::string::npos);
  EXPECT_NE(error(R"({"init_length_scale": "big"})").find("spgp.init_length_scale"),
            std::string::npos);
  EXPECT_NE(error(R"({"learn_pseudo_inputs": 1})").find("must be true or false"),
            std::string::npos);
  EXPECT_NE(error(R"([1, 2])").find("must be a JSON object"), std::string::npos);
  // a struct built by hand is validated by TrainSpgp
  SpgpConfig bad;
  bad.jitter = -1.0;
  const Dataset d = MakeSinData(20, 0.1, 14);
  EXPECT_NE(MessageOf<ConfigError>([&] { TrainSpgp(bad, d.x, d.y); }).find("jitter"),
            std::string::npos);
}

TEST(SpgpTest, DegenerateDataGivesClearErrorsOrFiniteModels) {
  const Dataset d = MakeSmooth2dData(40, 0.1, 15);
  // fewer samples than pseudo-inputs
  EXPECT_NE(MessageOf<ConfigError>([&] {
              TrainSpgp(SmallConfig(41, 5), d.x, d.y);
            }).find("pseudo_inputs: is 41 but there are only 40 training samples"),
            std::string::npos);
  // a constant input
  Dataset c = d;
  c.x.row(1).setConstant(0.25);
  EXPECT_NE(MessageOf<std::invalid_argument>([&] {
              TrainSpgp(SmallConfig(5, 5), c.x, c.y);
            }).find("input 1 is constant"),
            std::string::npos);
  // a constant output
  Dataset co = d;
  co.y.setConstant(3.0);
  EXPECT_NE(MessageOf<std::invalid_argument>([&] {
              TrainSpgp(SmallConfig(5, 5), co.x, co.y);
            }).find("output 0 is constant"),
            std::string::npos);
  // NaN and inf name the sample and the row
  Dataset n = d;
  n.x(1, 7) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(MessageOf<std::invalid_argument>([&] {
              TrainSpgp(SmallConfig(5, 5), n.x, n.y);
            }).find("training sample 7 (column 7) has a non-finite input 1"),
            std::string::npos);
  Dataset ni = d;
  ni.y(0, 12) = std::numeric_limits<double>::infinity();
  EXPECT_NE(MessageOf<std::invalid_argument>([&] {
              TrainSpgp(SmallConfig(5, 5), ni.x, ni.y);
            }).find("training sample 12 (column 12) has a non-finite output 0"),
            std::string::npos);
  // mismatched sizes
  EXPECT_NE(MessageOf<std::invalid_argument>([&] {
              TrainSpgp(SmallConfig(5, 5), d.x, d.y.leftCols(30));
            }).find("one column per sample"),
            std::string::npos);
  // every sample three times (so duplicate pseudo-inputs): the default jitter trains it
  Dataset dup;
  dup.x.resize(2, 36);
  dup.y.resize(1, 36);
  for (int i = 0; i < 36; ++i) {
    dup.x.col(i) = d.x.col(i % 12);
    dup.y.col(i) = d.y.col(i % 12);
  }
  const SpgpModel m = TrainSpgp(SmallConfig(20, 30), dup.x, dup.y);
  SpgpWorkspace ws(m);
  VectorXd mean(1), sd(1);
  for (long i = 0; i < d.size(); ++i) {
    Predict(m, &ws, d.x.col(i), mean, sd);
    ASSERT_TRUE(std::isfinite(mean(0)) && std::isfinite(sd(0)) && sd(0) > 0.0) << i;
  }
  EXPECT_TRUE(std::isfinite(m.out[0].fit.log_marginal_likelihood));
  // without jitter the duplicated pseudo-inputs make Kmm singular: a clear error, no NaN
  SpgpConfig nj = SmallConfig(20, 30);
  nj.jitter = 0.0;
  const std::string e = MessageOf<std::runtime_error>([&] { TrainSpgp(nj, dup.x, dup.y); });
  EXPECT_NE(e.find("SPGP output 0: at the initial hyperparameters Kmm + jitter"), std::string::npos)
      << e;
  EXPECT_NE(e.find("raise \"jitter\""), std::string::npos) << e;
}

TEST(SpgpTest, PredictDoesNotAllocate) {
  const Dataset train = MakeArmLikeData(2, 100, 0.05, 16);
  const SpgpModel model = TrainSpgp(SmallConfig(12, 10), train.x, train.y);
  SpgpWorkspace ws(model);
  VectorXd mean(2), sd(2);
  double sum = 0.0;
  test::StartCountingAllocations();
#ifdef ADB_CHECK_MALLOC
  Eigen::internal::set_is_malloc_allowed(false);
#endif
  for (long i = 0; i < train.size(); ++i) {
    Predict(model, &ws, train.x.col(i), mean);
    sum += mean(0);
    Predict(model, &ws, train.x.col(i), mean, sd);
    sum += sd(1);
  }
#ifdef ADB_CHECK_MALLOC
  Eigen::internal::set_is_malloc_allowed(true);
#endif
  const long allocations = test::StopCountingAllocations();
  EXPECT_TRUE(std::isfinite(sum));
  if (test::AllocationsAreCounted()) {
    EXPECT_EQ(allocations, 0);
  }
}

TEST(SpgpTest, RejectsMismatchedSizes) {
  const Dataset train = MakeSinData(30, 0.1, 17);
  const SpgpModel model = TrainSpgp(SmallConfig(5, 5), train.x, train.y);
  SpgpWorkspace ws(model);
  VectorXd x2(2), mean(1), mean2(2), sd2(2);
  EXPECT_THROW(Predict(model, &ws, x2, mean), std::exception);
  EXPECT_THROW(Predict(model, &ws, train.x.col(0), mean2), std::exception);
  EXPECT_THROW(Predict(model, &ws, train.x.col(0), mean, sd2), std::exception);
  const SpgpModel other = TrainSpgp(SmallConfig(6, 0), train.x, train.y);
  EXPECT_THROW(Predict(other, &ws, train.x.col(0), mean), std::exception);
}

TEST(SpgpTest, SaveLoadPredictsIdentically) {
  const Dataset train = MakeArmLikeData(2, 80, 0.05, 18);
  const SpgpModel model = TrainSpgp(SmallConfig(9, 10), train.x, train.y);
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / "adb_spgp_save_load_test.json";
  SaveSpgpModel(model, path);
  const SpgpModel loaded = LoadSpgpModel(path);
  std::filesystem::remove(path);
  EXPECT_EQ(loaded.n_pseudo(), 9);
  EXPECT_EQ(loaded.out[1].fit.stop, model.out[1].fit.stop);
  EXPECT_EQ(SpgpModelToJson(loaded), SpgpModelToJson(model));
  SpgpWorkspace wa(model), wb(loaded);
  VectorXd ma(2), sa(2), mb(2), sb(2);
  for (long i = 0; i < train.size(); ++i) {
    Predict(model, &wa, train.x.col(i), ma, sa);
    Predict(loaded, &wb, train.x.col(i), mb, sb);
    ASSERT_TRUE((ma.array() == mb.array()).all() && (sa.array() == sb.array()).all()) << i;
  }
  // a malformed file names the key
  nlohmann::json j = SpgpModelToJson(model);
  j["outputs"][1].erase("alpha");
  EXPECT_NE(MessageOf<ConfigError>([&] {
              SpgpModelFromJson(j, "m.json");
            }).find("m.json: outputs[1]: missing key \"alpha\""),
            std::string::npos);
}

}  // namespace
}  // namespace adb::learn
