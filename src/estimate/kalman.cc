#include "estimate/kalman.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <stdexcept>
#include <string>

namespace adb::estimate {
namespace {

using InnovationMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxUpdateRows, kMaxUpdateRows>;
using GainMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxLinearParams,
                                 kMaxUpdateRows>;  // d x n

void Symmetrize(ParamMatrix* P) { *P = 0.5 * (*P + P->transpose()).eval(); }

}  // namespace

RandomWalkKalman::RandomWalkKalman(const GaussianBelief& prior,
                                   const Eigen::Ref<const Eigen::MatrixXd>& Q)
    : d_(static_cast<int>(prior.mean.size())) {
  if (d_ < 1 || d_ > kMaxLinearParams) {
    throw std::invalid_argument("Kalman filter: context of size " + std::to_string(d_) +
                                ", must be 1.." + std::to_string(kMaxLinearParams));
  }
  if (prior.cov.rows() != d_ || prior.cov.cols() != d_ || Q.rows() != d_ || Q.cols() != d_) {
    throw std::invalid_argument("Kalman filter: the prior covariance and Q must be " +
                                std::to_string(d_) + " x " + std::to_string(d_));
  }
  if (!prior.mean.allFinite() || !prior.cov.allFinite() || !Q.allFinite()) {
    throw std::invalid_argument("Kalman filter: the prior and Q must be finite");
  }
  const Eigen::MatrixXd P0 = 0.5 * (prior.cov + prior.cov.transpose());
  if (Eigen::LLT<Eigen::MatrixXd>(P0).info() != Eigen::Success) {
    throw std::invalid_argument("Kalman filter: the prior covariance must be positive definite");
  }
  const Eigen::MatrixXd Qs = 0.5 * (Q + Q.transpose());
  const double qmin = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Qs).eigenvalues().minCoeff();
  if (qmin < -1e-12 * std::max(1.0, Qs.cwiseAbs().maxCoeff())) {
    throw std::invalid_argument(
        "Kalman filter: the transition covariance must be positive semidefinite");
  }
  prior_.mean = prior.mean;
  prior_.cov = P0;
  Q_ = Qs;
  Reset();
}

void RandomWalkKalman::Reset() {
  belief_ = prior_;
  steps_ = skipped_ = 0;
}

bool RandomWalkKalman::Update(const Eigen::Ref<const Eigen::VectorXd>& y,
                              const Eigen::Ref<const Eigen::VectorXd>& a,
                              const Eigen::Ref<const Eigen::MatrixXd>& B,
                              const Eigen::Ref<const Eigen::VectorXd>& r, GaussianBelief* b) const {
  const Eigen::Index n = y.size();
  if (n == 0 || n > kMaxUpdateRows || a.size() != n || r.size() != n || B.rows() != n ||
      B.cols() != d_) {
    throw std::invalid_argument("Kalman filter: observation sizes do not match");
  }
  if (!y.allFinite() || !a.allFinite() || !B.allFinite() || !r.allFinite() ||
      !(r.array() > 0.0).all()) {
    return false;
  }
  // innovation and its covariance S = B P B^T + R, factored
  ObservationVector v = y - a - B * b->mean;
  const GainMatrix PBt = b->cov * B.transpose();
  InnovationMatrix S = B * PBt;
  S.diagonal() += r;
  const Eigen::LLT<InnovationMatrix> llt(S);
  if (llt.info() != Eigen::Success) return false;
  // K = P B^T S^-1, from S K^T = B P
  GainMatrix K = llt.solve(PBt.transpose()).transpose();
  b->mean.noalias() += K * v;
  // Joseph form: (I - K B) P (I - K B)^T + K R K^T
  ParamMatrix IKB = -K * B;
  IKB.diagonal().array() += 1.0;
  ParamMatrix P = IKB * b->cov * IKB.transpose();
  P.noalias() += K * r.asDiagonal() * K.transpose();
  b->cov = P;
  Symmetrize(&b->cov);
  return true;
}

void RandomWalkKalman::Step(const Eigen::Ref<const Eigen::VectorXd>& y,
                            const Eigen::Ref<const Eigen::VectorXd>& a,
                            const Eigen::Ref<const Eigen::MatrixXd>& B,
                            const Eigen::Ref<const Eigen::VectorXd>& r) {
  if (steps_ > 0) belief_.cov += Q_;
  if (!Update(y, a, B, r, &belief_)) ++skipped_;
  ++steps_;
}

void RandomWalkKalman::StaticPosterior(const Eigen::Ref<const Eigen::VectorXd>& y,
                                       const Eigen::Ref<const Eigen::VectorXd>& a,
                                       const Eigen::Ref<const Eigen::MatrixXd>& B,
                                       const Eigen::Ref<const Eigen::VectorXd>& r,
                                       GaussianBelief* out) const {
  *out = prior_;
  Update(y, a, B, r, out);
}

std::vector<GaussianBelief> SmoothRandomWalk(const std::vector<GaussianBelief>& filtered,
                                             const Eigen::Ref<const Eigen::MatrixXd>& Q) {
  std::vector<GaussianBelief> s = filtered;
  for (std::size_t t = filtered.size(); t-- > 1;) {
    // predicted covariance of step t from t-1, and the smoother gain G = P_{t-1} P_pred^-1
    const GaussianBelief& f = filtered[t - 1];
    const Eigen::MatrixXd P_pred = f.cov + Q;
    const Eigen::LLT<Eigen::MatrixXd> llt(P_pred);
    const Eigen::MatrixXd G = llt.solve(f.cov.transpose()).transpose();
    s[t - 1].mean = f.mean + G * (s[t].mean - f.mean);
    Eigen::MatrixXd P = f.cov + G * (s[t].cov - P_pred) * G.transpose();
    s[t - 1].cov = 0.5 * (P + P.transpose());
  }
  return s;
}

}  // namespace adb::estimate
