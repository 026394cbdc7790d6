#pragma once

/// @file
/// The learned state of an LWPR learner: the receptive fields of every output, changed only by
/// Update (and LoadLwprModel). Predict reads it const, so several threads may predict from one
/// model at once, each with its own LwprWorkspace.
///
/// Storage (store what the configuration needs): each field keeps all of its statistics in one
/// contiguous buffer (`LwprField::data`) whose layout depends on n_in, the field's projection
/// count and diag_only (n_in metric entries with diagonal D, n_in² with full D). The centres and
/// the metric used to compute activations are kept apart, contiguous over all fields of an
/// output (`LwprSubModel::centre`, `LwprSubModel::metric`), because that is the one loop that
/// touches every field; they are blocked by four fields so that the scan computes four
/// activations at once.

#include <Eigen/Core>
#include <vector>

#include "learn/lwpr_config.h"

namespace adb::learn {

/// One receptive field (a local linear model with its PLS and distance-metric statistics).
struct LwprField {
  int n_reg = 0;             ///< current number of PLS projections
  bool trustworthy = false;  ///< has seen more than 2 n_in (discounted) samples
  double beta0 = 0.0;        ///< local offset: weighted mean of the normalised target
  double sum_e2 = 0.0;       ///< discounted weighted sum of squared fit errors
  double SSp = 0.0;          ///< sufficient statistic of the confidence bounds
  /// Everything else, contiguous; see FieldLayout in lwpr.cc:
  /// mean_x, var_x (n_in each); M's diagonal (diag_only, n_in) or D (n_in²); alpha, b, h
  /// (n_in or n_in² each); U, P, SXresYres, SSXres (n_in x n_reg each); beta, SSs2, SSYres, H,
  /// r, sum_w, sum_e_cv2, n_data, lambda, s (n_reg each).
  Eigen::VectorXd data;
};

/// The fields of one output dimension.
struct LwprSubModel {
  std::vector<LwprField> rfs;  ///< the receptive fields (n_rf)
  /// Field centres in normalised input space, in blocks of four fields: entry j of field k at
  /// (k / 4) 4 n_in + 4 j + k % 4; the unused slots of the last block are 0
  /// (n_in × n_rf rounded up to a multiple of 4).
  std::vector<double> centre;
  /// The activation metric of each field: with diag_only D's diagonal, blocked as `centre`;
  /// else the upper-triangular Cholesky factor M (D = MᵀM) row-major, field k at
  /// [k n_in², (k+1) n_in²).
  std::vector<double> metric;
  long n_pruned = 0;  ///< fields removed by pruning
  long n_capped = 0;  ///< samples that wanted a new field while at max_fields

  int n_rf() const { return static_cast<int>(rfs.size()); }
};

/// An LWPR model: per-output receptive fields plus the configuration it was built with.
struct LwprModel {
  /// An empty model (no fields yet) for `config`, which must be valid.
  /// @throws std::exception (ConfigError) if `config` is invalid.
  explicit LwprModel(const LwprConfig& config);

  /// The configuration the model was built with. Predict uses its structural part (n_in,
  /// n_out, norm_in, norm_out, kernel, diag_only, w_cutoff); Update takes its learning
  /// parameters from the LwprConfig passed to it, whose structural part must be the same.
  LwprConfig config;
  std::vector<LwprSubModel> sub;  ///< one per output (n_out)
  long n_data = 0;                ///< samples accepted by Update
  long n_rejected = 0;            ///< non-finite samples skipped (nonfinite = "skip")
  Eigen::VectorXd mean_x;         ///< running mean of the raw inputs (n_in), for information
  Eigen::VectorXd var_x;          ///< running variance of the raw inputs (n_in), for information

  int n_in() const { return config.n_in; }
  int n_out() const { return config.n_out; }
  /// Number of receptive fields of output `out`.
  int n_rf(int out) const { return sub[static_cast<std::size_t>(out)].n_rf(); }
};

}  // namespace adb::learn
