#include "estimate/reference_regressor.h"

#include <Eigen/QR>
#include <Eigen/SVD>
#include <sstream>
#include <stdexcept>

namespace adb::estimate {

ReferenceRegressor::ReferenceRegressor(Eigen::MatrixXd references)
    : references_(std::move(references)) {
  const Eigen::Index rows = references_.rows(), m = references_.cols();
  // scale each row to unit max-norm: the parameters' units differ (kg, kg m, kg m^2), the
  // rank must not
  Eigen::VectorXd d(rows);
  for (Eigen::Index i = 0; i < rows; ++i) {
    const double s = references_.row(i).cwiseAbs().maxCoeff();
    d[i] = s > 0.0 ? 1.0 / s : 1.0;
  }
  const Eigen::MatrixXd scaled = d.asDiagonal() * references_;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(scaled);
  singular_values_ = svd.singularValues();
  const double smax = singular_values_.size() > 0 ? singular_values_[0] : 0.0;
  int rank = 0;
  for (Eigen::Index i = 0; i < singular_values_.size(); ++i) {
    if (singular_values_[i] > 1e-9 * smax * static_cast<double>(std::max(rows, m))) ++rank;
  }
  if (rank < rows) {
    std::ostringstream os;
    os << "the " << m << " reference loads give rank " << rank << " where the " << rows - 1
       << " estimated parameters need " << rows
       << " (their parameter vectors with a constant 1 are not linearly independent; singular "
          "values";
    for (Eigen::Index i = 0; i < singular_values_.size(); ++i) os << ' ' << singular_values_[i];
    os << "): give references that differ in every estimated parameter, or estimate fewer";
    throw std::invalid_argument(os.str());
  }
  // W = Pi~^T (Pi~ Pi~^T)^-1 = (D Pi~)^+ D: with (D Pi~)^T = Q R (thin), (D Pi~)^+ = Q R^-T
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(scaled.transpose());
  const Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(m, rows);
  const Eigen::MatrixXd R = qr.matrixQR().topRows(rows).triangularView<Eigen::Upper>();
  // Q R^-T = (R^-1 Q^T)^T
  const Eigen::MatrixXd Wt = R.triangularView<Eigen::Upper>().solve(Q.transpose());
  W_ = Wt.transpose() * d.asDiagonal();
}

ReferenceRegressor ReferenceRegressor::Labeled(const Eigen::Ref<const Eigen::MatrixXd>& params) {
  const Eigen::Index p = params.rows(), m = params.cols();
  if (p < 1 || p > kMaxLinearParams) {
    throw std::invalid_argument("the number of estimated parameters must be 1.." +
                                std::to_string(kMaxLinearParams) + ", got " + std::to_string(p));
  }
  if (m > kMaxReferenceModels) {
    throw std::invalid_argument("at most " + std::to_string(kMaxReferenceModels) +
                                " reference loads, got " + std::to_string(m));
  }
  if (m < p + 1) {
    throw std::invalid_argument(std::to_string(m) + " reference loads cannot determine " +
                                std::to_string(p) +
                                " parameters and the load-free part: need at "
                                "least " +
                                std::to_string(p + 1));
  }
  if (!params.allFinite()) throw std::invalid_argument("a reference parameter is not finite");
  Eigen::MatrixXd ref(p + 1, m);
  ref.row(0).setOnes();
  ref.bottomRows(p) = params;
  return ReferenceRegressor(std::move(ref));
}

ReferenceRegressor ReferenceRegressor::Unlabeled(int m) {
  if (m < 2 || m > std::min(kMaxReferenceModels, kMaxLinearParams + 1)) {
    throw std::invalid_argument(
        "unlabeled references: need 2.." +
        std::to_string(std::min(kMaxReferenceModels, kMaxLinearParams + 1)) + " models, got " +
        std::to_string(m));
  }
  Eigen::MatrixXd ref = Eigen::MatrixXd::Zero(m, m);
  ref.triangularView<Eigen::Upper>().setOnes();
  return ReferenceRegressor(std::move(ref));
}

void ReferenceRegressor::Apply(const Eigen::Ref<const Eigen::MatrixXd>& G,
                               Eigen::Ref<Eigen::MatrixXd> Y) const {
  Y.noalias() = G * W_;
}

}  // namespace adb::estimate
