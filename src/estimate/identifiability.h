#pragma once

/// @file
/// Which inertial parameters a trajectory identifies (001 §II-A): the singular value
/// decomposition of the regressor stacked over the trajectory's samples sorts each parameter
/// into identifiable (its column is independent of the others), identifiable only in a linear
/// combination with others (the null space has a component along it) or unidentifiable (its
/// column is zero). Columns are normalised first, so the classification does not depend on the
/// parameters' units; the singular values reported are those of the normalised matrix.
///
/// Rows are accumulated into a triangular factor (Givens rotations, as the least-squares
/// estimators do), so a long trajectory costs no memory.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "estimate/least_squares.h"

namespace adb::estimate {

enum class Identifiability {
  kIdentifiable,
  kLinearCombination,  // only together with other parameters
  kUnidentifiable,     // no effect on the torques along the trajectory
};

/// "identifiable", "linear_combination", "unidentifiable".
const char* IdentifiabilityName(Identifiability c);

struct IdentifiabilityReport {
  std::vector<Identifiability> classes;  // per parameter
  Eigen::VectorXd singular_values;       // of the column-normalised stacked regressor
  Eigen::VectorXd column_norms;          // root mean square of each column over the rows
  int rank = 0;
  /// The parameters the trajectory identifies, in order.
  std::vector<int> identifiable() const;
};

/// Accumulates regressor rows and classifies their columns.
class IdentifiabilityAccumulator {
 public:
  /// `n` columns (1..kMaxLinearParams).
  explicit IdentifiabilityAccumulator(int n);
  /// Adds the rows of `Y` (any number x n); non-finite rows are skipped. Allocation-free.
  void Add(const Eigen::Ref<const Eigen::MatrixXd>& Y);
  long rows() const { return rows_; }

  /// The classification: a singular value below `rank_tolerance` times the largest counts as
  /// zero; a column whose norm is below `rank_tolerance` times the largest is unidentifiable; a
  /// parameter whose null-space component exceeds `null_tolerance` is in a linear combination.
  IdentifiabilityReport Classify(double rank_tolerance = 1e-7, double null_tolerance = 1e-4) const;

 private:
  int n_;
  ParamMatrix R_;
  ParamVector a_;
  long rows_ = 0;
};

}  // namespace adb::estimate
