// Tests for estimate/hmm.cc.

#include "estimate/hmm.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "fixture.h"
#include "learn/alloc_counter.h"  // tests/learn
#include "sanitizers.h"

namespace adb::estimate {
namespace {

// the umbrella world (Russell & Norvig, ch. 15): rain stays with 0.7; an umbrella is seen with
// probability 0.9 on rainy days and 0.2 otherwise; uniform prior
HmmModel Umbrella() {
  Eigen::MatrixXd t(2, 2);
  t << 0.7, 0.3, 0.3, 0.7;
  return MakeHmm(t, Eigen::Vector2d(0.5, 0.5));
}
Eigen::Vector2d UmbrellaLik(bool umbrella) {
  return umbrella ? Eigen::Vector2d(std::log(0.9), std::log(0.2))
                  : Eigen::Vector2d(std::log(0.1), std::log(0.8));
}

TEST(HmmTest, FilterMatchesHandComputedUmbrellaWorld) {
  const HmmModel m = Umbrella();
  HmmBelief b(m);
  FilterStep(m, &b, UmbrellaLik(true));
  // day 1: (0.5 0.9, 0.5 0.2) / 0.55
  EXPECT_NEAR(std::exp(b.log_posterior()[0]), 9.0 / 11.0, 1e-14);
  EXPECT_EQ(b.argmax(), 0);
  FilterStep(m, &b, UmbrellaLik(true));
  // day 2: prediction (6.9, 4.1) / 11, weighed (6.21, 0.82) / 11
  EXPECT_NEAR(std::exp(b.log_posterior()[0]), 6.21 / 7.03, 1e-14);
  EXPECT_NEAR(std::exp(b.log_posterior()[1]), 0.82 / 7.03, 1e-14);
  // evidence p(u1) p(u2 | u1) = 0.55 * 7.03 / 11
  EXPECT_NEAR(b.log_evidence(), std::log(0.55 * 7.03 / 11.0), 1e-13);
  EXPECT_EQ(b.steps(), 2);
}

TEST(HmmTest, SmootherMatchesHandComputedUmbrellaWorld) {
  const HmmModel m = Umbrella();
  Eigen::MatrixXd lik(2, 2);
  lik.col(0) = UmbrellaLik(true);
  lik.col(1) = UmbrellaLik(true);
  Eigen::MatrixXd post;
  const double evidence = Smooth(m, lik, &post);
  // day 1 given both: alpha (9, 2) / 11 times beta (0.69, 0.41)
  EXPECT_NEAR(std::exp(post(0, 0)), 6.21 / 7.03, 1e-14);
  // day 2: the filtered value
  EXPECT_NEAR(std::exp(post(0, 1)), 6.21 / 7.03, 1e-14);
  EXPECT_NEAR(evidence, std::log(0.55 * 7.03 / 11.0), 1e-13);
}

TEST(HmmTest, ViterbiMatchesHandComputedUmbrellaWorld) {
  const HmmModel m = Umbrella();
  const bool seen[] = {true, true, false, true, true};
  Eigen::MatrixXd lik(2, 5);
  for (int t = 0; t < 5; ++t) lik.col(t) = UmbrellaLik(seen[t]);
  double log_prob = 0.0;
  const std::vector<int> path = Viterbi(m, lik, &log_prob);
  EXPECT_EQ(path, (std::vector<int>{0, 0, 1, 0, 0}));
  // 0.5 0.9 * 0.7 0.9 * 0.3 0.8 * 0.3 0.9 * 0.7 0.9
  EXPECT_NEAR(log_prob, std::log(0.5 * 0.9 * 0.7 * 0.9 * 0.3 * 0.8 * 0.3 * 0.9 * 0.7 * 0.9), 1e-13);
}

// every path of a small HMM enumerated: filter, smoother and Viterbi against the exact joint
TEST(HmmTest, AllThreeMatchExhaustiveEnumeration) {
  const int k = 3, n = 6;
  Eigen::MatrixXd t(k, k);
  t << 0.8, 0.15, 0.05, 0.1, 0.7, 0.2, 0.25, 0.25, 0.5;
  const HmmModel m = MakeHmm(t, Eigen::Vector3d(0.2, 0.3, 0.5));
  Rng rng(5);
  Eigen::MatrixXd lik(k, n);
  for (int i = 0; i < k; ++i) {
    for (int s = 0; s < n; ++s) lik(i, s) = rng.Uniform(-4.0, 0.0);
  }
  // enumerate: joint probability of every path (filtered marginals use prefixes)
  Eigen::MatrixXd smooth_exact = Eigen::MatrixXd::Zero(k, n),
                  filt_exact = Eigen::MatrixXd::Zero(k, n);
  double best = -1.0, total = 0.0;
  std::vector<int> best_path(n), c(n, 0);
  std::function<void(int, double)> walk = [&](int s, double p) {
    for (int j = 0; j < k; ++j) {
      c[s] = j;
      const double q =
          p * (s == 0 ? 0.2 * (j == 0) + 0.3 * (j == 1) + 0.5 * (j == 2) : t(c[s - 1], j)) *
          std::exp(lik(j, s));
      filt_exact(j, s) += q;
      if (s + 1 < n) {
        walk(s + 1, q);
        continue;
      }
      total += q;
      for (int r = 0; r < n; ++r) smooth_exact(c[r], r) += q;
      if (q > best) {
        best = q;
        best_path = c;
      }
    }
  };
  walk(0, 1.0);
  smooth_exact /= total;
  for (int s = 0; s < n; ++s) filt_exact.col(s) /= filt_exact.col(s).sum();

  HmmBelief b(m);
  for (int s = 0; s < n; ++s) {
    FilterStep(m, &b, lik.col(s));
    EXPECT_TRUE(
        test::CompareMatrices(b.log_posterior().array().exp().matrix(), filt_exact.col(s), 1e-13))
        << s;
  }
  EXPECT_NEAR(b.log_evidence(), std::log(total), 1e-12);
  Eigen::MatrixXd post;
  EXPECT_NEAR(Smooth(m, lik, &post), std::log(total), 1e-12);
  EXPECT_TRUE(test::CompareMatrices(post.array().exp().matrix(), smooth_exact, 1e-13));
  double log_prob = 0.0;
  EXPECT_EQ(Viterbi(m, lik, &log_prob), best_path);
  EXPECT_NEAR(log_prob, std::log(best), 1e-12);
}

TEST(HmmTest, StayHmmSpreadsTheRestEvenly) {
  const HmmModel m = MakeStayHmm(4, 0.999);
  EXPECT_NEAR(std::exp(m.log_transition(0, 0)), 0.999, 1e-15);
  EXPECT_NEAR(std::exp(m.log_transition(2, 1)), 0.001 / 3, 1e-15);
  EXPECT_NEAR(std::exp(m.log_prior[3]), 0.25, 1e-15);
  EXPECT_NO_THROW(MakeStayHmm(1, 0.5));
  EXPECT_NO_THROW(MakeStayHmm(3, 1.0));
  EXPECT_NO_THROW(MakeStayHmm(3, 0.0));
}

// a million steps of strongly peaked likelihoods: in linear space the product underflows
// after about 15 steps; in log space the belief stays normalised and follows the truth
TEST(HmmTest, LogSpaceIsStableOverAMillionSteps) {
  ADB_REPETITION_TEST("HmmTest.UninformativeStepsAreSkipped");
  const int k = 3;
  const long n = 1000000;
  const HmmModel m = MakeStayHmm(k, 0.999);
  HmmBelief b(m);
  Rng rng(11);
  Eigen::MatrixXd lik(k, n);
  std::vector<int> truth(n);
  int c = 0;
  long right = 0;
  Eigen::Vector3d l;
  for (long s = 0; s < n; ++s) {
    if (rng.Uniform(0.0, 1.0) < 0.001) c = (c + 1 + static_cast<int>(rng.Index(k - 1))) % k;
    truth[s] = c;
    // the true context is likelier by 4 nats on average, with noise of 3 nats, around -50
    for (int i = 0; i < k; ++i) l[i] = -50.0 + (i == c ? 4.0 : 0.0) + 3.0 * rng.Gaussian();
    lik.col(s) = l;
    FilterStep(m, &b, l);
    right += b.argmax() == c;
    ASSERT_TRUE(b.log_posterior().allFinite() || (b.log_posterior().array() <= 0).all()) << s;
    if (s % 1000 == 0) {
      ASSERT_NEAR(LogSumExp(b.log_posterior()), 0.0, 1e-12) << s;
    }
  }
  EXPECT_NEAR(LogSumExp(b.log_posterior()), 0.0, 1e-12);
  EXPECT_EQ(b.skipped(), 0);
  EXPECT_TRUE(std::isfinite(b.log_evidence()));
  EXPECT_GT(static_cast<double>(right) / n, 0.9);
  // smoothing and Viterbi over the whole record: finite, normalised and at least as accurate
  Eigen::MatrixXd post;
  EXPECT_TRUE(std::isfinite(Smooth(m, lik, &post)));
  EXPECT_NEAR(LogSumExp(post.col(n / 2)), 0.0, 1e-12);
  const std::vector<int> smoothed = ColumnArgmax(post);
  double lp = 0.0;
  const std::vector<int> path = Viterbi(m, lik, &lp);
  EXPECT_TRUE(std::isfinite(lp));
  long right_s = 0, right_v = 0;
  for (long s = 0; s < n; ++s) {
    right_s += smoothed[s] == truth[s];
    right_v += path[s] == truth[s];
  }
  EXPECT_GE(right_s, right);
  EXPECT_GE(right_v, right);
}

TEST(HmmTest, UninformativeStepsAreSkipped) {
  const HmmModel m = MakeStayHmm(2, 0.9);
  HmmBelief b(m);
  const double inf = std::numeric_limits<double>::infinity();
  FilterStep(m, &b, Eigen::Vector2d(-1.0, -3.0));
  FilterStep(m, &b, Eigen::Vector2d(-inf, -inf));
  EXPECT_EQ(b.skipped(), 1);
  EXPECT_TRUE(b.log_posterior().allFinite());
  EXPECT_NEAR(LogSumExp(b.log_posterior()), 0.0, 1e-14);
  FilterStep(m, &b, Eigen::Vector2d(std::nan(""), 0.0));
  EXPECT_EQ(b.skipped(), 2);
  // -inf on one context rules it out
  FilterStep(m, &b, Eigen::Vector2d(-inf, -5.0));
  EXPECT_EQ(b.argmax(), 1);
  EXPECT_EQ(b.log_posterior()[0], -inf);
  Eigen::Vector2d post;
  StaticPosterior(m.log_prior, Eigen::Vector2d(-inf, -inf), post);
  EXPECT_TRUE(test::CompareMatrices(post, m.log_prior, 0.0));
}

TEST(HmmTest, FilterStepDoesNotAllocate) {
  const HmmModel m = MakeStayHmm(6, 0.999);
  HmmBelief b(m);
  Eigen::VectorXd l = Eigen::VectorXd::LinSpaced(6, -3.0, 0.0), post(6);
  test::StartCountingAllocations();
#ifdef ADB_CHECK_MALLOC
  Eigen::internal::set_is_malloc_allowed(false);
#endif
  for (int s = 0; s < 100; ++s) {
    FilterStep(m, &b, l);
    StaticPosterior(m.log_prior, l, post);
  }
#ifdef ADB_CHECK_MALLOC
  Eigen::internal::set_is_malloc_allowed(true);
#endif
  EXPECT_EQ(test::StopCountingAllocations(), 0);
  EXPECT_EQ(b.argmax(), 5);
}

TEST(HmmTest, BadParametersAreClearErrors) {
  auto message = [](const std::function<void()>& f) -> std::string {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "(no error)";
  };
  EXPECT_NE(message([] { MakeStayHmm(0); }).find("K: must be at least 1"), std::string::npos);
  EXPECT_NE(message([] { MakeStayHmm(3, 1.5); }).find("stay_probability: must be in [0, 1]"),
            std::string::npos);
  EXPECT_NE(message([] { MakeStayHmm(3, -0.1); }).find("stay_probability"), std::string::npos);
  EXPECT_NE(message([] { MakeStayHmm(3, std::nan("")); }).find("stay_probability"),
            std::string::npos);
  Eigen::MatrixXd t(2, 2);
  t << 0.5, 0.6, 0.5, 0.5;
  EXPECT_NE(
      message([&] { MakeHmm(t, Eigen::Vector2d(0.5, 0.5)); }).find("transition[0]: must sum to 1"),
      std::string::npos);
  t << 1.2, -0.2, 0.5, 0.5;
  EXPECT_NE(message([&] {
              MakeHmm(t, Eigen::Vector2d(0.5, 0.5));
            }).find("transition[0][0]: must be in [0, 1]"),
            std::string::npos);
  t << 0.5, 0.5, 0.5, 0.5;
  EXPECT_NE(message([&] { MakeHmm(t, Eigen::Vector2d(0.7, 0.5)); }).find("prior: must sum to 1"),
            std::string::npos);
  EXPECT_NE(message([&] { MakeHmm(Eigen::MatrixXd(0, 0), Eigen::VectorXd(0)); }).find("K"),
            std::string::npos);
  HmmBelief three(MakeStayHmm(3));
  EXPECT_THROW(FilterStep(MakeStayHmm(2), &three, Eigen::Vector2d(0, 0)), std::exception);
}

}  // namespace
}  // namespace adb::estimate
