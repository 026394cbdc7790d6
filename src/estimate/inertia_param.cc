#include "estimate/inertia_param.h"

#include <Eigen/Cholesky>
#include <cmath>

namespace adb::estimate {
namespace {

// U of theta (upper triangular, U(3, 3) = e^alpha)
Eigen::Matrix4d UpperFactor(const LogCholeskyVector& th) {
  const double e = std::exp(th[kLogCholeskyAlpha]);
  Eigen::Matrix4d U;
  U << std::exp(th[1]), th[4], th[6], th[7],  //
      0.0, std::exp(th[2]), th[5], th[8],     //
      0.0, 0.0, std::exp(th[3]), th[9],       //
      0.0, 0.0, 0.0, 1.0;
  return e * U;
}

}  // namespace

PseudoInertia PseudoInertiaFromParams(const InertialVector& pi) {
  Eigen::Matrix3d I;
  I << pi[4], pi[5], pi[6], pi[5], pi[7], pi[8], pi[6], pi[8], pi[9];
  PseudoInertia J;
  J.topLeftCorner<3, 3>() = 0.5 * I.trace() * Eigen::Matrix3d::Identity() - I;
  J.topRightCorner<3, 1>() = pi.segment<3>(1);
  J.bottomLeftCorner<1, 3>() = pi.segment<3>(1).transpose();
  J(3, 3) = pi[0];
  return J;
}

InertialVector ParamsFromPseudoInertia(const PseudoInertia& J) {
  // I = tr(Sigma) 1 - Sigma
  const Eigen::Matrix3d S = J.topLeftCorner<3, 3>();
  const double tr = S.trace();
  InertialVector pi;
  pi << J(3, 3), J(0, 3), J(1, 3), J(2, 3), tr - S(0, 0), -S(0, 1), -S(0, 2), tr - S(1, 1),
      -S(1, 2), tr - S(2, 2);
  return pi;
}

bool IsPhysicallyConsistent(const InertialVector& pi) {
  if (!pi.allFinite() || !(pi[0] > 0.0)) return false;
  // J / m: the mass-normalised pseudo-inertia, so that the test does not depend on units
  const PseudoInertia J = PseudoInertiaFromParams(pi) / pi[0];
  const Eigen::LLT<PseudoInertia> llt(J);
  if (llt.info() != Eigen::Success) return false;
  const Eigen::Matrix4d L = llt.matrixL();
  return (L.diagonal().array() > 0.0).all();
}

InertialVector ParamsFromLogCholesky(const LogCholeskyVector& theta) {
  const Eigen::Matrix4d U = UpperFactor(theta);
  const PseudoInertia J = U * U.transpose();
  return ParamsFromPseudoInertia(J);
}

void ParamsFromLogCholesky(const LogCholeskyVector& theta, InertialVector* pi,
                           InertialJacobian* dpi_dtheta) {
  const Eigen::Matrix4d U = UpperFactor(theta);
  const PseudoInertia J = U * U.transpose();
  *pi = ParamsFromPseudoInertia(J);
  // dJ = dU U^T + U dU^T; dU is U for alpha, else one entry (i, j) of value v:
  // (dU U^T)_ab = v delta_ai U_bj
  static constexpr int kRow[10] = {0, 0, 1, 2, 0, 1, 0, 0, 1, 2};
  static constexpr int kCol[10] = {0, 0, 1, 2, 1, 2, 2, 3, 3, 3};
  dpi_dtheta->col(kLogCholeskyAlpha) = 2.0 * (*pi);
  for (int k = 1; k < 10; ++k) {
    const int i = kRow[k], j = kCol[k];
    // the entry's derivative: e^alpha e^d for the diagonal, e^alpha for the others
    const double v = k < kLogCholeskyS ? U(i, j) : U(3, 3);
    PseudoInertia dJ = PseudoInertia::Zero();
    dJ.row(i) += v * U.col(j).transpose();
    dJ.col(i) += v * U.col(j);
    dpi_dtheta->col(k) = ParamsFromPseudoInertia(dJ);
  }
}

bool LogCholeskyFromParams(const InertialVector& pi, LogCholeskyVector* theta) {
  if (!IsPhysicallyConsistent(pi)) return false;
  const PseudoInertia J = PseudoInertiaFromParams(pi);
  const double m = J(3, 3);
  const Eigen::Vector3d t = J.topRightCorner<3, 1>() / m;
  // A A^T = Sigma / m - t t^T, A upper triangular: a Cholesky factorisation from the bottom
  const Eigen::Matrix3d S = J.topLeftCorner<3, 3>() / m - t * t.transpose();
  const double a33 = std::sqrt(S(2, 2));
  const double a23 = S(1, 2) / a33, a13 = S(0, 2) / a33;
  const double a22 = std::sqrt(S(1, 1) - a23 * a23);
  const double a12 = (S(0, 1) - a13 * a23) / a22;
  const double a11 = std::sqrt(S(0, 0) - a12 * a12 - a13 * a13);
  LogCholeskyVector th;
  th << 0.5 * std::log(m), std::log(a11), std::log(a22), std::log(a33), a12, a23, a13, t[0], t[1],
      t[2];
  if (!th.allFinite()) return false;
  *theta = th;
  return true;
}

}  // namespace adb::estimate
