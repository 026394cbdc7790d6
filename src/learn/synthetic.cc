#include "learn/synthetic.h"

#include <algorithm>
#include <cmath>

#include "common/check.h"
#include "common/rng.h"

namespace adb::learn {

double Cross(double x1, double x2) {
  const double a = std::exp(-10.0 * x1 * x1);
  const double b = std::exp(-50.0 * x2 * x2);
  const double c = 1.25 * std::exp(-5.0 * (x1 * x1 + x2 * x2));
  return std::max(a, std::max(b, c));
}

Dataset MakeCrossData(long n, double noise_sd, std::uint64_t seed) {
  Rng rng(seed, "cross");
  Dataset d{Eigen::MatrixXd(2, n), Eigen::MatrixXd(1, n)};
  for (long i = 0; i < n; ++i) {
    d.x(0, i) = rng.Uniform(-1.0, 1.0);
    d.x(1, i) = rng.Uniform(-1.0, 1.0);
    d.y(0, i) = Cross(d.x(0, i), d.x(1, i)) + noise_sd * rng.Gaussian();
  }
  return d;
}

Dataset MakeCrossGrid() {
  Dataset d{Eigen::MatrixXd(2, 41 * 41), Eigen::MatrixXd(1, 41 * 41)};
  long k = 0;
  for (int i = 0; i < 41; ++i) {
    for (int j = 0; j < 41; ++j, ++k) {
      d.x(0, k) = -1.0 + 0.05 * j;
      d.x(1, k) = -1.0 + 0.05 * i;
      d.y(0, k) = Cross(d.x(0, k), d.x(1, k));
    }
  }
  return d;
}

Dataset MakeArm21Data(long n, double noise_sd, std::uint64_t seed) {
  return MakeArmLikeData(7, n, noise_sd, seed);
}

Dataset MakeArmLikeData(int n_joints, long n, double noise_sd, std::uint64_t seed) {
  const int kJ = n_joints;
  constexpr int kH = 3;
  constexpr int kMaxJ = 16;
  ADB_THROW_UNLESS(n_joints >= 1 && n_joints <= kMaxJ);
  // the fixed "robot": deterministic coefficients, independent of the trajectory seed
  Rng coef(7, "arm21_model");
  Eigen::MatrixXd a(kJ, kJ), b(kJ, kJ), c(kJ, kJ);
  Eigen::VectorXd g(kJ), visc(kJ);
  for (int i = 0; i < kJ; ++i) {
    for (int j = 0; j < kJ; ++j) {
      a(i, j) = i == j ? coef.Uniform(1.0, 2.0) : coef.Uniform(-0.2, 0.2);
      b(i, j) = coef.Uniform(-0.5, 0.5);
      c(i, j) = coef.Uniform(-0.3, 0.3);
    }
    g(i) = coef.Uniform(2.0, 10.0);
    visc(i) = coef.Uniform(0.1, 0.5);
  }
  // the trajectory: per joint a sum of kH sines of three shared frequencies (so the states lie
  // on a 3-torus in the 21-D input space, as rhythmic robot data lies on a low-dimensional
  // manifold), the same for every seed
  constexpr double kOmega[kH] = {0.6, 1.1, 1.7};
  Rng traj(11, "arm21_trajectory");
  Rng rng(seed, "arm21_samples");
  double amp[kMaxJ][kH], om[kMaxJ][kH], ph[kMaxJ][kH], off[kMaxJ];
  for (int j = 0; j < kJ; ++j) {
    off[j] = traj.Uniform(-0.5, 0.5);
    for (int h = 0; h < kH; ++h) {
      amp[j][h] = traj.Uniform(0.1, 0.5);
      om[j][h] = kOmega[h];
      ph[j][h] = traj.Uniform(0.0, 6.283185307179586);
    }
  }
  Dataset d{Eigen::MatrixXd(3 * kJ, n), Eigen::MatrixXd(kJ, n)};
  // the seed picks where on the trajectory the samples start
  const double t0 = rng.Uniform(0.0, 1e5);
  Eigen::VectorXd q(kJ), qd(kJ), qdd(kJ);
  for (long k = 0; k < n; ++k) {
    const double t = t0 + 0.01 * static_cast<double>(k);
    for (int j = 0; j < kJ; ++j) {
      q(j) = off[j];
      qd(j) = 0.0;
      qdd(j) = 0.0;
      for (int h = 0; h < kH; ++h) {
        const double arg = om[j][h] * t + ph[j][h];
        q(j) += amp[j][h] * std::sin(arg);
        qd(j) += amp[j][h] * om[j][h] * std::cos(arg);
        qdd(j) -= amp[j][h] * om[j][h] * om[j][h] * std::sin(arg);
      }
    }
    for (int i = 0; i < kJ; ++i) {
      double tau = g(i) * std::cos(q(i) + 0.5 * q((i + 1) % kJ)) + visc(i) * qd(i);
      for (int j = 0; j < kJ; ++j) {
        tau += (a(i, j) + b(i, j) * std::cos(q(i) - q(j))) * qdd(j);
        tau += c(i, j) * std::sin(q(i) - q(j)) * qd(j) * qd(j);
      }
      d.y(i, k) = tau + noise_sd * rng.Gaussian();
    }
    d.x.block(0, k, kJ, 1) = q;
    d.x.block(kJ, k, kJ, 1) = qd;
    d.x.block(2 * kJ, k, kJ, 1) = qdd;
  }
  return d;
}

}  // namespace adb::learn
