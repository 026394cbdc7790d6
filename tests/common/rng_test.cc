// Tests for common/rng.cc.

#include "common/rng.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numeric>
#include <vector>

namespace adb {
namespace {

// The literal values below come from tests/common/rng_reference.py, an independent Python
// implementation of MT19937-64 from the standard's definition (checked there against the
// standard's fixed value: the 10000th output of a default-seeded mt19937_64 is
// 9981545732273789042), of the stream seed and of the draws from their definitions (top 53
// bits; Marsaglia's polar method; Lemire's bounded integers; Fisher–Yates from the back). A
// standard library whose distributions the draws went through would give other numbers. The
// uniform draws are exact arithmetic (compared exactly); the normal ones call the C library's
// log (compared to 4 ulps).

TEST(RngTest, EngineIsTheStandardsMt19937_64) {
  std::mt19937_64 e;
  e.discard(9999);
  EXPECT_EQ(e(), 9981545732273789042ULL);
  Rng r(42);
  EXPECT_EQ(r.engine()(), 13930160852258120406ULL);
  EXPECT_EQ(r.engine()(), 11788048577503494824ULL);
}

TEST(RngTest, DeriveSeedIsPinned) {
  EXPECT_EQ(DeriveSeed(42, "joint_noise"), 15484691661211211178ULL);
}

TEST(RngTest, GaussianFirstDrawsArePinned) {
  // five samples from three accepted pairs; the third pair of draws falls outside the unit disc
  // (s = 1.31) and is rejected
  Rng r(42);
  const std::array<double, 5> expected = {1.2938204232729367, 0.7049882664208599,
                                          0.3979773961837887, -0.5740948067202614,
                                          1.118555052457478};
  for (const double e : expected) EXPECT_DOUBLE_EQ(r.Gaussian(), e);
}

TEST(RngTest, UniformFirstDrawsArePinned) {
  Rng r(42);
  // (13930160852258120406 >> 11) 2^-53 = 0.75515553..., then -2 + 5 u
  EXPECT_EQ(r.Uniform(-2.0, 3.0), 1.7757776647726948);
  EXPECT_EQ(r.Uniform(-2.0, 3.0), 1.1951569692734871);
  EXPECT_EQ(r.Uniform(-2.0, 3.0), 1.760726003740133);
  Rng v(7, "variation");
  EXPECT_EQ(v.Uniform01(), 0.7169191050754986);
  EXPECT_EQ(v.Uniform01(), 0.24757316129259688);
  EXPECT_EQ(v.Uniform01(), 0.08286155671678141);
}

TEST(RngTest, IndexFirstDrawsArePinned) {
  Rng r(42);
  const std::array<std::uint64_t, 8> expected = {7, 6, 7, 1, 9, 0, 5, 3};
  for (const std::uint64_t e : expected) EXPECT_EQ(r.Index(10), e);
  // n = 3 2^62: a draw is rejected when its low word is below 2^64 mod n = 2^62 (the second
  // engine output, 11788048577503494824, is divisible by 4 and is rejected)
  Rng big(42);
  const std::array<std::uint64_t, 4> expected_big = {
      10447620639193590304ULL, 10405972518350806087ULL, 1885340489403866746ULL,
      12496778590071329535ULL};
  for (const std::uint64_t e : expected_big) EXPECT_EQ(big.Index(3ULL << 62), e);
  EXPECT_THROW(big.Index(0), std::exception);
}

TEST(RngTest, DerivedStreamIsPinned) {
  Rng r(42, "joint_noise");
  EXPECT_DOUBLE_EQ(r.Gaussian(), -0.34343921738426003);
  EXPECT_DOUBLE_EQ(r.Gaussian(), 1.2041860399857307);
  EXPECT_DOUBLE_EQ(r.Gaussian(), 1.086262417793958);
}

TEST(RngTest, ShuffleIsPinned) {
  std::vector<int> v(10);
  std::iota(v.begin(), v.end(), 0);
  Rng r(42);
  Shuffle(v.begin(), v.end(), &r);
  EXPECT_EQ(v, (std::vector<int>{3, 4, 1, 2, 9, 8, 0, 6, 5, 7}));
}

TEST(RngTest, SameSeedSameStreamSameSamples) {
  Rng a(42, "joint_noise"), b(42, "joint_noise");
  for (int i = 0; i < 100; ++i) EXPECT_EQ(a.Gaussian(), b.Gaussian());
}

TEST(RngTest, StreamsAndSeedsAreIndependent) {
  Rng a(42, "q"), b(42, "qd"), c(43, "q");
  EXPECT_NE(a.Gaussian(), b.Gaussian());
  Rng a2(42, "q");
  EXPECT_NE(a2.Gaussian(), c.Gaussian());
  EXPECT_NE(DeriveSeed(1, "x"), DeriveSeed(2, "x"));
}

TEST(RngTest, UniformStaysInRange) {
  Rng r(7);
  for (int i = 0; i < 1000; ++i) {
    const double u = r.Uniform(-2.0, 3.0);
    EXPECT_GE(u, -2.0);
    EXPECT_LT(u, 3.0);
  }
}

// the moments of many draws: the algorithms are the right ones, not only repeatable
TEST(RngTest, DrawsHaveTheirDistributionsMoments) {
  Rng r(3);
  constexpr int kN = 200000;
  double sum = 0.0, sum2 = 0.0, sum4 = 0.0, usum = 0.0;
  std::array<int, 7> counts{};
  for (int i = 0; i < kN; ++i) {
    const double g = r.Gaussian();
    sum += g;
    sum2 += g * g;
    sum4 += g * g * g * g;
    usum += r.Uniform01();
    ++counts[r.Index(7)];
  }
  EXPECT_NEAR(sum / kN, 0.0, 0.01);
  EXPECT_NEAR(sum2 / kN, 1.0, 0.01);
  EXPECT_NEAR(sum4 / kN, 3.0, 0.06);
  EXPECT_NEAR(usum / kN, 0.5, 0.003);
  for (const int c : counts) EXPECT_NEAR(c / static_cast<double>(kN), 1.0 / 7.0, 0.004);
}

}  // namespace
}  // namespace adb
