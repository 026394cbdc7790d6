#include "estimate/identifiability.h"

#include <Eigen/SVD>
#include <cmath>
#include <stdexcept>

namespace adb::estimate {

const char* IdentifiabilityName(Identifiability c) {
  switch (c) {
    case Identifiability::kIdentifiable:
      return "identifiable";
    case Identifiability::kLinearCombination:
      return "linear_combination";
    case Identifiability::kUnidentifiable:
      return "unidentifiable";
  }
  return "?";
}

std::vector<int> IdentifiabilityReport::identifiable() const {
  std::vector<int> out;
  for (std::size_t i = 0; i < classes.size(); ++i) {
    if (classes[i] == Identifiability::kIdentifiable) out.push_back(static_cast<int>(i));
  }
  return out;
}

IdentifiabilityAccumulator::IdentifiabilityAccumulator(int n) : n_(n) {
  if (n < 1 || n > kMaxLinearParams) {
    throw std::invalid_argument("identifiability: " + std::to_string(n) + " columns, must be 1.." +
                                std::to_string(kMaxLinearParams));
  }
  R_ = ParamMatrix::Zero(n, n);
  a_.resize(n);
}

void IdentifiabilityAccumulator::Add(const Eigen::Ref<const Eigen::MatrixXd>& Y) {
  for (Eigen::Index i = 0; i < Y.rows(); ++i) {
    a_ = Y.row(i).transpose();
    if (!a_.allFinite()) continue;
    RotateRowIntoFactor(n_, a_, 0.0, &R_, nullptr);
    ++rows_;
  }
}

IdentifiabilityReport IdentifiabilityAccumulator::Classify(double rank_tolerance,
                                                           double null_tolerance) const {
  IdentifiabilityReport report;
  report.classes.assign(n_, Identifiability::kUnidentifiable);
  report.singular_values = Eigen::VectorXd::Zero(n_);
  // Q is orthogonal: the columns of R have the norms of the stacked regressor's columns
  const Eigen::MatrixXd R = R_.triangularView<Eigen::Upper>();
  Eigen::VectorXd norms = R.colwise().norm().transpose();
  report.column_norms = norms / std::sqrt(static_cast<double>(std::max<long>(rows_, 1)));
  const double max_norm = norms.size() > 0 ? norms.maxCoeff() : 0.0;
  if (rows_ == 0 || max_norm <= 0.0) return report;
  std::vector<int> live;
  for (int j = 0; j < n_; ++j) {
    if (norms[j] > rank_tolerance * max_norm) live.push_back(j);
  }
  Eigen::MatrixXd S(n_, static_cast<Eigen::Index>(live.size()));
  for (std::size_t c = 0; c < live.size(); ++c) S.col(c) = R.col(live[c]) / norms[live[c]];
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(S, Eigen::ComputeFullV);
  const Eigen::VectorXd& sv = svd.singularValues();
  report.singular_values.head(sv.size()) = sv;
  const double smax = sv.size() > 0 ? sv[0] : 0.0;
  int rank = 0;
  for (Eigen::Index i = 0; i < sv.size(); ++i) {
    if (sv[i] > rank_tolerance * smax) ++rank;
  }
  report.rank = rank;
  const Eigen::MatrixXd null_space =
      svd.matrixV().rightCols(static_cast<Eigen::Index>(live.size()) - rank);
  for (std::size_t c = 0; c < live.size(); ++c) {
    const double along = null_space.cols() > 0 ? null_space.row(c).norm() : 0.0;
    report.classes[live[c]] = along > null_tolerance ? Identifiability::kLinearCombination
                                                     : Identifiability::kIdentifiable;
  }
  return report;
}

}  // namespace adb::estimate
