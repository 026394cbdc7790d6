#include "estimate/pidm.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <nanoflann.hpp>
#include <stdexcept>
#include <string>

namespace adb::estimate {
namespace {

std::string Show(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// one condition's scaled inputs, a sample per row (the k-d tree's layout)
using PointMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using KdTree = nanoflann::KDTreeEigenMatrixAdaptor<PointMatrix, -1, nanoflann::metric_L2_Simple>;

void CheckConditions(const std::vector<ConditionData>& conditions) {
  if (conditions.empty()) throw std::invalid_argument("alignment: no conditions");
  const Eigen::Index d = conditions[0].inputs.rows(), n = conditions[0].outputs.rows();
  if (d == 0 || n == 0) throw std::invalid_argument("alignment: no inputs or no outputs");
  for (std::size_t m = 0; m < conditions.size(); ++m) {
    const ConditionData& c = conditions[m];
    const std::string where = "alignment: condition " + std::to_string(m);
    if (c.inputs.cols() == 0) throw std::invalid_argument(where + " has no samples");
    if (c.inputs.rows() != d || c.outputs.rows() != n || c.outputs.cols() != c.inputs.cols()) {
      throw std::invalid_argument(where + ": its inputs are " + std::to_string(c.inputs.rows()) +
                                  " x " + std::to_string(c.inputs.cols()) + " and outputs " +
                                  std::to_string(c.outputs.rows()) + " x " +
                                  std::to_string(c.outputs.cols()) + ", condition 0's " +
                                  std::to_string(d) + " x T and " + std::to_string(n) + " x T");
    }
    if (!c.inputs.allFinite() || !c.outputs.allFinite()) {
      throw std::invalid_argument(where + " has a value that is not finite");
    }
  }
}

// each input's standard deviation over all samples (1 where it is constant)
Eigen::VectorXd PooledScale(const std::vector<ConditionData>& conditions) {
  const Eigen::Index d = conditions[0].inputs.rows();
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(d), sum2 = Eigen::VectorXd::Zero(d);
  double count = 0.0;
  for (const ConditionData& c : conditions) {
    sum += c.inputs.rowwise().sum();
    count += static_cast<double>(c.inputs.cols());
  }
  const Eigen::VectorXd mean = sum / count;
  for (const ConditionData& c : conditions) {
    sum2 += (c.inputs.colwise() - mean).rowwise().squaredNorm();
  }
  Eigen::VectorXd scale = (sum2 / count).cwiseSqrt();
  for (Eigen::Index i = 0; i < d; ++i) {
    if (!(scale[i] > 1e-12 * (1.0 + std::abs(mean[i])))) scale[i] = 1.0;
  }
  return scale;
}

}  // namespace

AlignedData AlignConditions(const std::vector<ConditionData>& conditions,
                            const AlignmentOptions& options) {
  CheckConditions(conditions);
  const int M = static_cast<int>(conditions.size());
  const Eigen::Index d = conditions[0].inputs.rows(), n = conditions[0].outputs.rows();
  if (options.reference < 0 || options.reference >= M) {
    throw std::invalid_argument("alignment: reference condition " +
                                std::to_string(options.reference) + " of " + std::to_string(M));
  }
  if (!(options.max_distance >= 0.0)) {
    throw std::invalid_argument("alignment: max_distance must be >= 0");
  }
  AlignedData out;
  if (options.scale.size() == 0) {
    out.scale = PooledScale(conditions);
  } else {
    if (options.scale.size() != d || !options.scale.allFinite() ||
        !(options.scale.minCoeff() > 0.0)) {
      throw std::invalid_argument("alignment: the scale must be " + std::to_string(d) +
                                  " positive finite values");
    }
    out.scale = options.scale;
  }
  const Eigen::ArrayXd inv_scale = out.scale.array().inverse();

  // a k-d tree over each condition's scaled inputs
  std::vector<PointMatrix> points(static_cast<std::size_t>(M));
  std::vector<std::unique_ptr<KdTree>> trees(static_cast<std::size_t>(M));
  for (int m = 0; m < M; ++m) {
    const std::size_t k = static_cast<std::size_t>(m);
    points[k] = (conditions[k].inputs.array().colwise() * inv_scale).matrix().transpose();
    trees[k] = std::make_unique<KdTree>(static_cast<std::size_t>(d), std::cref(points[k]), 10);
  }

  // every candidate's nearest neighbour in each condition; kept when all are close
  const ConditionData& ref = conditions[static_cast<std::size_t>(options.reference)];
  const Eigen::Index T = ref.inputs.cols();
  out.candidates = T;
  Eigen::MatrixXi nn(M, T);
  Eigen::VectorXd worst(T);
  std::vector<Eigen::Index> kept;
  kept.reserve(static_cast<std::size_t>(T));
  const double max_d2 = options.max_distance * options.max_distance;
  for (Eigen::Index t = 0; t < T; ++t) {
    const Eigen::VectorXd x = points[static_cast<std::size_t>(options.reference)].row(t);
    double far2 = 0.0;
    for (int m = 0; m < M; ++m) {
      if (m == options.reference) {
        nn(m, t) = static_cast<int>(t);
        continue;
      }
      Eigen::Index index = 0;
      double d2 = 0.0;
      trees[static_cast<std::size_t>(m)]->query(x.data(), 1, &index, &d2);
      nn(m, t) = static_cast<int>(index);
      far2 = std::max(far2, d2);
    }
    worst[t] = std::sqrt(far2);
    if (far2 <= max_d2) kept.push_back(t);
  }
  if (kept.empty()) {
    throw std::invalid_argument(
        "alignment: no input is within max_distance " + Show(options.max_distance) +
        " of every condition (the closest: " + Show(worst.minCoeff()) + ")");
  }

  const Eigen::Index C = static_cast<Eigen::Index>(kept.size());
  out.contents.resize(d, C);
  out.torques.resize(M, n * C);
  out.neighbours.resize(M, C);
  out.distance.resize(C);
  for (Eigen::Index c = 0; c < C; ++c) {
    const Eigen::Index t = kept[static_cast<std::size_t>(c)];
    out.contents.col(c) = ref.inputs.col(t);
    out.distance[c] = worst[t];
    for (int m = 0; m < M; ++m) {
      const int s = nn(m, t);
      out.neighbours(m, c) = s;
      out.torques.row(m).segment(c * n, n) =
          conditions[static_cast<std::size_t>(m)].outputs.col(s).transpose();
    }
  }
  return out;
}

EigenModels ExtractEigenModels(const Eigen::MatrixXd& torques, const EigenModelOptions& options) {
  const Eigen::Index M = torques.rows();
  if (M == 0 || torques.cols() == 0) throw std::invalid_argument("eigen-models: no data");
  if (!torques.allFinite()) throw std::invalid_argument("eigen-models: a torque is not finite");
  const Eigen::Index rank_max = std::min(M, torques.cols());
  if (options.dimensions < 0 || options.dimensions > rank_max) {
    throw std::invalid_argument("eigen-models: J = " + std::to_string(options.dimensions) +
                                " with " + std::to_string(M) + " conditions (J must be in [1, " +
                                std::to_string(rank_max) + "], or 0 to choose it)");
  }
  if (!(options.explained > 0.0 && options.explained <= 1.0)) {
    throw std::invalid_argument("eigen-models: the explained fraction must be in (0, 1], got " +
                                Show(options.explained));
  }
  const Eigen::BDCSVD<Eigen::MatrixXd> svd(torques, Eigen::ComputeThinU | Eigen::ComputeThinV);
  EigenModels out;
  out.singular_values = svd.singularValues();
  const double total = out.singular_values.squaredNorm();
  if (!(total > 0.0)) throw std::invalid_argument("eigen-models: the torques are all zero");
  Eigen::Index J = options.dimensions;
  if (J == 0) {
    // the smallest J that keeps the fraction (with a relative tolerance for exact ranks)
    double kept = 0.0;
    while (J < rank_max) {
      kept += out.singular_values[J] * out.singular_values[J];
      ++J;
      if (kept >= options.explained * total * (1.0 - 1e-12)) break;
    }
  }
  out.explained = out.singular_values.head(J).squaredNorm() / total;
  out.weights = svd.matrixU().leftCols(J);
  out.basis = out.singular_values.head(J).asDiagonal() * svd.matrixV().leftCols(J).transpose();
  return out;
}

Eigen::MatrixXd BasisTargets(const EigenModels& models, int j, int n) {
  if (j < 0 || j >= models.dimensions()) {
    throw std::invalid_argument("eigen-models: no eigen-model " + std::to_string(j));
  }
  if (n <= 0 || models.basis.cols() % n != 0) {
    throw std::invalid_argument("eigen-models: " + std::to_string(models.basis.cols()) +
                                " targets are not a multiple of " + std::to_string(n) + " outputs");
  }
  const Eigen::RowVectorXd row = models.basis.row(j);
  return Eigen::Map<const Eigen::MatrixXd>(row.data(), n, models.basis.cols() / n);
}

}  // namespace adb::estimate
