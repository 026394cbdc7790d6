#pragma once

/// @file
/// Physically consistent rigid-body inertia and its log-Cholesky parameterisation
/// (Rucker & Wensing, RA-L 2022; consistency as J > 0: Wensing, Kim & Slotine, RA-L 2017).
///
/// The ten inertial parameters, in the order of the link regressor (sim::LinkRegressor),
///
///   pi = [m, m cx, m cy, m cz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz]
///
/// with the rotational inertia I about the frame's origin, are linear in the 4 x 4
/// pseudo-inertia
///
///   J = [ Sigma  h ]     Sigma = 1/2 tr(I) 1 - I  (the second moment of mass about the origin),
///       [ h^T    m ]     h = m c.
///
/// A body is physically consistent (positive mass, positive-definite inertia about its centre
/// of mass satisfying the triangle inequalities) if and only if J is positive definite. The
/// log-Cholesky coordinates theta = [alpha, d1, d2, d3, s12, s23, s13, t1, t2, t3] map every
/// point of R^10 to such a body, smoothly and one to one:
///
///   J = U U^T,  U = e^alpha [ e^d1  s12   s13   t1 ]
///                           [ 0     e^d2  s23   t2 ]
///                           [ 0     0     e^d3  t3 ]
///                           [ 0     0     0     1  ]
///
/// so that m = e^(2 alpha), the centre of mass c = t, and the inertia per unit mass about the
/// centre of mass is tr(A A^T) 1 - A A^T for the upper-left 3 x 3 block A of U / e^alpha.
///
/// Every function here is allocation-free.

#include <Eigen/Core>

namespace adb::estimate {

using InertialVector = Eigen::Matrix<double, 10, 1>;     // pi, the regressor's order
using LogCholeskyVector = Eigen::Matrix<double, 10, 1>;  // theta
using InertialJacobian = Eigen::Matrix<double, 10, 10>;  // d pi / d theta
using PseudoInertia = Eigen::Matrix4d;                   // J

/// Indices into theta.
inline constexpr int kLogCholeskyAlpha = 0;  // alpha = log(m) / 2
inline constexpr int kLogCholeskyD = 1;      // d1..d3: log of A's diagonal [log m]
inline constexpr int kLogCholeskyS = 4;      // s12, s23, s13: A's off-diagonal [m]
inline constexpr int kLogCholeskyT = 7;      // t1..t3: the centre of mass [m]

/// The pseudo-inertia of `pi` (linear).
PseudoInertia PseudoInertiaFromParams(const InertialVector& pi);

/// The inertial parameters of the pseudo-inertia `J` (linear; the inverse of the above on
/// symmetric J).
InertialVector ParamsFromPseudoInertia(const PseudoInertia& J);

/// Whether `pi` is a physically consistent body: finite and J positive definite (a Cholesky
/// factorisation of J / m with positive pivots; m > 0 is checked first).
bool IsPhysicallyConsistent(const InertialVector& pi);

/// The body of `theta` (every theta gives a consistent one, up to overflow of e^(2 alpha)).
InertialVector ParamsFromLogCholesky(const LogCholeskyVector& theta);

/// The body of `theta` and the Jacobian d pi / d theta (10 x 10) in closed form.
void ParamsFromLogCholesky(const LogCholeskyVector& theta, InertialVector* pi,
                           InertialJacobian* dpi_dtheta);

/// The log-Cholesky coordinates of the consistent body `pi`, written into `theta`; false (theta
/// untouched) if `pi` is not consistent.
bool LogCholeskyFromParams(const InertialVector& pi, LogCholeskyVector* theta);

}  // namespace adb::estimate
