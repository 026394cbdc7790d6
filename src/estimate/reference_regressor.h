#pragma once

/// @file
/// The regressor from a set of learned models (001 §IV-V). Models g^1..g^m of the same arm,
/// each learned under a reference load with parameter vector pi~_i = [1, pi_i], satisfy
/// G(x) = [g^1(x) .. g^m(x)] = Y(x) Pi~ (001 eq. 12), Y = [c, Y_n] being the load-free torque c
/// and the regressor columns of the parameters. So
///
///   Y^(x) = G(x) Pi~^T (Pi~ Pi~^T)^-1                                           (001 eq. 13)
///
/// Its first column is the load-free part c^(x). Without labels (001 §V), l + 1 models and an
/// arbitrary full-rank A Pi~ give Y A^-1 = G (A Pi~)^-1 (eq. 18) and, from it, a transformed
/// load A pi. Here A Pi~ is upper triangular with every entry on and above the diagonal 1 (its
/// first row all ones, so the first column stays the load-free part).
///
/// The weights W = Pi~^T (Pi~ Pi~^T)^-1 are computed once (a QR factorisation of the row-scaled
/// Pi~^T: no inverse of the possibly ill-conditioned Pi~ Pi~^T); each step is Y^ = G W.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "estimate/least_squares.h"

namespace adb::estimate {

/// The largest number of reference models.
inline constexpr int kMaxReferenceModels = 16;

using ModelOutputs = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxUpdateRows,
                                   kMaxReferenceModels>;  // G: joints x models
using RegressorEstimate = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxUpdateRows,
                                        kMaxLinearParams + 1>;  // joints x (1 + p)

/// Immutable: the weights that turn m model outputs into the regressor of p parameters.
class ReferenceRegressor {
 public:
  /// From labeled references: `params` (p x m), column i the chosen parameters of reference i.
  /// @throws std::invalid_argument when m < p + 1, m > kMaxReferenceModels, p out of
  ///         1..kMaxLinearParams, a value is not finite, or [1; params] does not have rank p + 1
  ///         (the message gives the rank and the singular values): then the references do not
  ///         determine the regressor and nothing is solved.
  static ReferenceRegressor Labeled(const Eigen::Ref<const Eigen::MatrixXd>& params);

  /// From m = l + 1 unlabeled references: p = l transformed parameters (001 eq. 18).
  /// @throws std::invalid_argument for m < 2 or m > min(kMaxReferenceModels, kMaxLinearParams+1).
  static ReferenceRegressor Unlabeled(int m);

  int num_models() const { return static_cast<int>(W_.rows()); }
  int num_params() const { return static_cast<int>(W_.cols()) - 1; }
  /// The (augmented) reference parameters, (1 + p) x m: [1; params], or A Pi~ unlabeled.
  const Eigen::MatrixXd& references() const { return references_; }
  /// W (m x (1 + p)).
  const Eigen::MatrixXd& weights() const { return W_; }
  /// Singular values of the row-scaled reference matrix (largest first): how well the
  /// references separate the parameters.
  const Eigen::VectorXd& singular_values() const { return singular_values_; }

  /// Y^ = G W: `G` joints x m (the models' outputs at one input), `Y` joints x (1 + p).
  /// Allocation-free for joints <= kMaxUpdateRows.
  void Apply(const Eigen::Ref<const Eigen::MatrixXd>& G, Eigen::Ref<Eigen::MatrixXd> Y) const;

 private:
  explicit ReferenceRegressor(Eigen::MatrixXd references);
  Eigen::MatrixXd references_, W_;
  Eigen::VectorXd singular_values_;
};

}  // namespace adb::estimate
