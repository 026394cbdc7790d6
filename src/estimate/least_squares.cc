#include "estimate/least_squares.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace adb::estimate {

SqrtInformationLeastSquares::SqrtInformationLeastSquares(
    int n, const LeastSquaresOptions& options, const Eigen::Ref<const Eigen::VectorXd>& prior_mean,
    const Eigen::Ref<const Eigen::VectorXd>& scale)
    : n_(n), options_(options) {
  if (n < 1 || n > kMaxLinearParams) {
    throw std::invalid_argument("least squares: " + std::to_string(n) + " parameters, must be 1.." +
                                std::to_string(kMaxLinearParams));
  }
  if (!(options.forgetting > 0.0 && options.forgetting <= 1.0)) {
    throw std::invalid_argument("forgetting must be in (0, 1], got " +
                                std::to_string(options.forgetting));
  }
  if (!(options.ridge >= 0.0) || !std::isfinite(options.ridge)) {
    throw std::invalid_argument("ridge must be >= 0, got " + std::to_string(options.ridge));
  }
  if (prior_mean.size() != n || scale.size() != n) {
    throw std::invalid_argument("least squares: prior mean and scale need " + std::to_string(n) +
                                " entries");
  }
  if (!prior_mean.allFinite() || !(scale.array() > 0.0).all() || !scale.allFinite()) {
    throw std::invalid_argument("least squares: the prior mean must be finite and every scale > 0");
  }
  prior_mean_ = prior_mean;
  scale_ = scale;
  a_.resize(n_);
  Reset();
}

void SqrtInformationLeastSquares::Reset() {
  // the prior as information: sqrt(ridge) I on theta / scale - mean / scale, i.e. z = 0 in the
  // shifted coordinates u = (theta - mean) / scale that the factor works in
  R_ = ParamMatrix::Identity(n_, n_) * std::sqrt(options_.ridge);
  z_ = ParamVector::Zero(n_);
  updates_ = skipped_ = 0;
}

void RotateRowIntoFactor(int n, ParamVector& a, double b, ParamMatrix* R, ParamVector* z) {
  ParamMatrix& r = *R;
  for (int k = 0; k < n; ++k) {
    const double ak = a[k];
    if (ak == 0.0) continue;
    const double rkk = r(k, k);
    const double h = std::hypot(rkk, ak);
    const double c = rkk / h, s = ak / h;
    r(k, k) = h;
    for (int j = k + 1; j < n; ++j) {
      const double rkj = r(k, j), aj = a[j];
      r(k, j) = c * rkj + s * aj;
      a[j] = -s * rkj + c * aj;
    }
    if (z != nullptr) {
      const double zk = (*z)[k];
      (*z)[k] = c * zk + s * b;
      b = -s * zk + c * b;
    }
  }
}

void SqrtInformationLeastSquares::Update(const Eigen::Ref<const Eigen::MatrixXd>& Y,
                                         const Eigen::Ref<const Eigen::VectorXd>& r) {
  const double lambda = options_.forgetting;
  if (lambda < 1.0) {
    const double f = std::sqrt(lambda);
    R_.triangularView<Eigen::Upper>() *= f;
    z_ *= f;
    // top the prior back up by what forgetting took from it: (1 - lambda) ridge per update
    if (options_.ridge > 0.0) {
      const double w = std::sqrt((1.0 - lambda) * options_.ridge);
      for (int k = 0; k < n_; ++k) {
        a_.setZero();
        a_[k] = w;
        RotateRowIntoFactor(n_, a_, 0.0, &R_, &z_);
      }
    }
  }
  for (Eigen::Index i = 0; i < Y.rows(); ++i) {
    // in shifted, scaled coordinates: Y theta = Y (mean + scale u), so the row is Y scale and
    // the target r - Y mean
    a_ = Y.row(i).transpose().cwiseProduct(scale_);
    const double b = r[i] - Y.row(i).dot(prior_mean_);
    if (!a_.allFinite() || !std::isfinite(b)) {
      ++skipped_;
      continue;
    }
    RotateRowIntoFactor(n_, a_, b, &R_, &z_);
  }
  ++updates_;
}

void SqrtInformationLeastSquares::Estimate(Eigen::Ref<Eigen::VectorXd> theta) const {
  // back substitution; a direction without information (zero pivot) stays at the prior
  double max_pivot = 0.0;
  for (int k = 0; k < n_; ++k) max_pivot = std::max(max_pivot, std::abs(R_(k, k)));
  const double tiny = 1e-12 * max_pivot;
  for (int k = n_ - 1; k >= 0; --k) {
    double u = 0.0;
    if (std::abs(R_(k, k)) > tiny && max_pivot > 0.0) {
      double s = z_[k];
      for (int j = k + 1; j < n_; ++j) s -= R_(k, j) * theta[j];
      u = s / R_(k, k);
    }
    theta[k] = u;  // u for now; scaled below
  }
  for (int k = 0; k < n_; ++k) theta[k] = prior_mean_[k] + scale_[k] * theta[k];
}

}  // namespace adb::estimate
