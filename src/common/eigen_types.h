#pragma once

/// @file
/// Eigen types used across adaptbench. Joint-space quantities use bounded dynamic sizes
/// (at most kMaxDof entries) so they hold a 3- or 7-DOF arm without heap allocation.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace adb {

/// Largest number of actuated joints a robot may have.
inline constexpr int kMaxDof = 7;

using Vector3d = Eigen::Vector3d;
using Matrix3d = Eigen::Matrix3d;
using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector10d = Eigen::Matrix<double, 10, 1>;
using Isometry3d = Eigen::Isometry3d;

/// A joint-space vector of nq <= kMaxDof entries; never allocates.
using VectorUpTo7d = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxDof, 1>;
/// An nq x nq joint-space matrix; never allocates.
using MatrixUpTo7d = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxDof, kMaxDof>;
/// A 6 x nq Jacobian; never allocates.
using Matrix6xUpTo7d = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxDof>;
/// The nq x 10 inertial regressor of one link; never allocates.
using MatrixUpTo7x10d = Eigen::Matrix<double, Eigen::Dynamic, 10, 0, kMaxDof, 10>;

}  // namespace adb
