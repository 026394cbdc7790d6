// Tests for sim/sensors.cc.

#include "sim/sensors.h"

#include <gtest/gtest.h>

#include "fixture.h"

namespace adb::sim {
namespace {

std::vector<double> Record(const SensorConfig& cfg, std::uint64_t seed) {
  SensorState s(cfg, 3, seed);
  Measurement m;
  std::vector<double> out;
  for (int k = 0; k < 50; ++k) {
    const Eigen::Vector3d q(0.1 * k, 0.2, -0.3), qd(1.0, 0.01 * k, 0.0), tau(1, 2, 3);
    s.Measure(q, qd, tau, 1e-3, &m);
    for (int i = 0; i < 3; ++i) out.insert(out.end(), {m.q[i], m.qd[i], m.qdd[i], m.tau[i]});
  }
  return out;
}

TEST(SensorsTest, SameSeedSameMeasurementsDifferentSeedDifferent) {
  const SensorConfig cfg{0.001, 0.01, 0.1, 0.0};
  EXPECT_EQ(Record(cfg, 5), Record(cfg, 5));
  EXPECT_NE(Record(cfg, 5), Record(cfg, 6));
}

TEST(SensorsTest, NoNoiseMeasuresTheTruthAndDifferentiatesVelocity) {
  SensorState s(SensorConfig{}, 3, 1);
  Measurement m;
  s.Measure(Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(4, 5, 6), 1e-3, &m);
  EXPECT_TRUE(m.qdd.isZero());
  s.Measure(Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(0.001, -0.002, 0), Eigen::Vector3d(4, 5, 6),
            1e-3, &m);
  EXPECT_TRUE(test::CompareMatrices(m.q, Eigen::Vector3d(1, 2, 3), 0.0));
  EXPECT_TRUE(test::CompareMatrices(m.tau, Eigen::Vector3d(4, 5, 6), 0.0));
  EXPECT_TRUE(test::CompareMatrices(m.qdd, Eigen::Vector3d(1, -2, 0), 1e-12));
}

TEST(SensorsTest, LowPassReducesAccelerationNoise) {
  SensorConfig raw{0, 0.01, 0, 0}, filtered{0, 0.01, 0, 20.0};
  auto spread = [](const SensorConfig& c) {
    SensorState s(c, 1, 9);
    Measurement m;
    double sum2 = 0;
    for (int k = 0; k < 2000; ++k) {
      s.Measure(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1), 1e-3,
                &m);
      if (k > 100) sum2 += m.qdd[0] * m.qdd[0];
    }
    return std::sqrt(sum2 / 1899);
  };
  EXPECT_LT(spread(filtered), 0.2 * spread(raw));
}

TEST(SensorsTest, NegativeDeviationIsRejected) {
  EXPECT_THROW(SensorState(SensorConfig{-0.1, 0, 0, 0}, 3, 1), std::exception);
}

}  // namespace
}  // namespace adb::sim
