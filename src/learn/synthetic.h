#pragma once

/// @file
/// Synthetic regression problems for LWPR's tests, benchmarks and instruction counts: the 2-D
/// "cross" function of the LWPR papers and a 21-input, 7-output inverse-dynamics-like problem.

#include <Eigen/Core>
#include <cstdint>

namespace adb::learn {

/// Samples as columns: inputs (n_in x n) and targets (n_out x n).
struct Dataset {
  Eigen::MatrixXd x;
  Eigen::MatrixXd y;
  long size() const { return static_cast<long>(x.cols()); }
};

/// The cross function max(exp(-10 x1²), exp(-50 x2²), 1.25 exp(-5 (x1² + x2²))).
double Cross(double x1, double x2);

/// `n` points uniform in [-1, 1]² with cross targets plus N(0, noise_sd²) noise.
Dataset MakeCrossData(long n, double noise_sd, std::uint64_t seed);

/// The noiseless cross function on the 41 x 41 grid over [-1, 1]².
Dataset MakeCrossGrid();

/// A 7-joint arm-like inverse-dynamics problem: inputs (q, qd, qdd) (21) sampled at 100 Hz along
/// one fixed smooth joint trajectory (three shared frequencies, so the inputs lie on a 3-torus),
/// starting at a time the seed picks, targets the torques (7) of a fixed smooth
/// nonlinear model (configuration-dependent inertia, Coriolis-like, gravity-like and viscous
/// terms) plus N(0, noise_sd²) noise. Not a physical robot: a stand-in with the structure and
/// dimensions of SARCOS-style data.
Dataset MakeArm21Data(long n, double noise_sd, std::uint64_t seed);

/// The same construction for `n_joints` joints (3 n_joints inputs, n_joints outputs), e.g. 3
/// for a 9-input problem. MakeArm21Data(n, sd, seed) is MakeArmLikeData(7, n, sd, seed).
/// @throws std::exception unless 1 <= n_joints <= 16.
Dataset MakeArmLikeData(int n_joints, long n, double noise_sd, std::uint64_t seed);

}  // namespace adb::learn
