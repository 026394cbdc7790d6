// Tests for common/rng.cc.

#include "common/rng.h"

#include <gtest/gtest.h>

namespace adb {
namespace {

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

}  // namespace
}  // namespace adb
