#pragma once

/// @file
/// Linear least squares for parameters that enter linearly, `r = Y theta + noise` (one block of
/// rows per step), in square-root information form: the upper-triangular factor R of the
/// (forgetting-weighted) information matrix and z = Q^T r are updated by Givens rotations, and
/// the estimate solves R theta = z by back substitution. No normal equations are formed and no
/// matrix is inverted, so an ill-conditioned regressor costs accuracy in its weak directions
/// only. With forgetting 1 this is batch least squares over all rows so far (001 eq. 7); with
/// lambda < 1 it is recursive least squares whose memory is 1 / (1 - lambda) updates.
///
/// Each parameter may be given a scale (its typical magnitude, used to precondition) and a
/// prior (mean and ridge weight in scaled units); the prior is kept at its weight under
/// forgetting (its information is topped up each update by what forgetting took away), so
/// directions the data do not excite stay at the prior instead of drifting.
///
/// Fixed maximum sizes: no update allocates.

#include <Eigen/Core>

namespace adb::estimate {

/// The largest number of parameters the estimators take (the ten inertial parameters of one
/// link, or ten transformed ones).
inline constexpr int kMaxLinearParams = 10;
/// The largest number of rows one update takes (the joints of one step).
inline constexpr int kMaxUpdateRows = 7;

using ParamVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxLinearParams, 1>;
using ParamMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxLinearParams, kMaxLinearParams>;

struct LeastSquaresOptions {
  /// lambda in (0, 1]: the weight of an update's rows falls by lambda per later update.
  double forgetting = 1.0;
  /// The prior's weight in scaled units (>= 0): a parameter the data never excite stays at its
  /// prior mean; 0 leaves it unestimated (reported as zero information).
  double ridge = 0.0;
};

/// Rotates the row (a, b) into the upper-triangular `R` (n x n) and right-hand side `z` by Givens
/// rotations, so that R^T R gains a a^T and R^T z gains a b; `a` is overwritten. `z` may be null
/// (only the factor is kept; `b` is ignored). Allocation-free.
void RotateRowIntoFactor(int n, ParamVector& a, double b, ParamMatrix* R, ParamVector* z);

/// Square-root information least squares; one per estimation problem; not thread-safe.
class SqrtInformationLeastSquares {
 public:
  /// `n` parameters (1..kMaxLinearParams) with the given prior mean and scale (> 0) of each.
  /// @throws std::invalid_argument for sizes out of range, a forgetting factor outside (0, 1],
  ///         a negative or non-finite ridge, or a scale that is not positive and finite.
  SqrtInformationLeastSquares(int n, const LeastSquaresOptions& options,
                              const Eigen::Ref<const Eigen::VectorXd>& prior_mean,
                              const Eigen::Ref<const Eigen::VectorXd>& scale);

  int size() const { return n_; }
  const LeastSquaresOptions& options() const { return options_; }

  /// Forgets the data: back to the prior.
  void Reset();

  /// One update with the rows `Y` (rows x n, rows <= kMaxUpdateRows) and targets `r` (rows):
  /// first the old information is discounted by lambda, then the rows are added.
  /// Non-finite rows are skipped (counted in skipped()). Allocation-free.
  void Update(const Eigen::Ref<const Eigen::MatrixXd>& Y,
              const Eigen::Ref<const Eigen::VectorXd>& r);

  /// The current estimate (n). Directions with no information (ridge 0, never excited) read as
  /// the prior mean. Allocation-free.
  void Estimate(Eigen::Ref<Eigen::VectorXd> theta) const;

  /// The triangular factor in scaled units (R^T R is the information matrix of theta / scale).
  const ParamMatrix& factor() const { return R_; }
  long updates() const { return updates_; }
  long skipped() const { return skipped_; }

 private:
  int n_;
  LeastSquaresOptions options_;
  ParamVector prior_mean_, scale_, a_;
  ParamMatrix R_;
  ParamVector z_;
  long updates_ = 0, skipped_ = 0;
};

}  // namespace adb::estimate
