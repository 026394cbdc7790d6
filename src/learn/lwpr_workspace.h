#pragma once

/// @file
/// Per-thread scratch of LWPR's Update and Predict: everything they write except the model.
/// Sized once from the model, so that Update and Predict do not allocate (Update does when it
/// adds a field or a projection). One workspace belongs to one thread at a time.

#include <Eigen/Core>
#include <vector>

#include "learn/lwpr_model.h"

namespace adb::learn {

/// A field whose activation passed the scan.
struct LwprActive {
  int index;  ///< field index in LwprSubModel::rfs
  double w;   ///< activation
  double q;   ///< squared distance (x - c)ᵀ D (x - c)
};

/// Scratch for one thread.
class LwprWorkspace {
 public:
  /// Scratch sized for `model` (its n_in, n_out, projection cap and max_fields).
  explicit LwprWorkspace(const LwprModel& model);

  int n_in() const { return static_cast<int>(xn.size()); }
  int n_out() const { return static_cast<int>(yn.size()); }

  // results of the last Update, per output (n_out)
  Eigen::VectorXd yp;     ///< prediction of the updated fields after the update (raw units)
  Eigen::VectorXd max_w;  ///< largest activation above w_cutoff (0 when none)

  // scratch
  Eigen::VectorXd xn;              ///< normalised input (n_in)
  Eigen::VectorXd yn;              ///< normalised target (n_out)
  Eigen::VectorXd dx;              ///< x - c (n_in)
  Eigen::VectorXd xmz;             ///< x - mean_x (n_in)
  Eigen::VectorXd mdx;             ///< M dx (n_in)
  Eigen::MatrixXd xres;            ///< PLS input residuals (n_in x max_reg)
  Eigen::VectorXd s;               ///< projections (max_reg)
  Eigen::VectorXd e_cv;            ///< residuals per stage before the update (max_reg)
  Eigen::VectorXd ytarget;         ///< PLS targets per stage (max_reg)
  Eigen::VectorXd ps;              ///< s ./ SSs2 where the projection has enough data (max_reg)
  Eigen::MatrixXd md;              ///< M D (full D only)
  Eigen::VectorXd row_sq;          ///< squared norms of M's rows (full D); D's diagonal (diag_only)
  Eigen::VectorXd x_lanes;         ///< xn with every entry twice, for the scan (2 n_in)
  std::vector<int> scan_index;     ///< fields below the scan's bound (capacity max_fields)
  Eigen::VectorXd scan_q;          ///< their squared distances (max_fields)
  std::vector<LwprActive> active;  ///< fields above the cutoff (capacity max_fields)
};

}  // namespace adb::learn
