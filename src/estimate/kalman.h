#pragma once

/// @file
/// A Kalman filter for a continuous context under a random walk (paper 000 §IV, Table II):
///
///   observation  y_t = a_t + B_t c_t + eta_t,   eta_t ~ N(0, diag(r_t))   (n values)
///   transition   c_{t+1} = c_t + zeta_t,        zeta_t ~ N(0, Q)          (d values)
///
/// with a_t, B_t and r_t given per step (e.g. the augmented model and the LWPR confidence bounds
/// at the measured state). The update is in Joseph form with the innovation covariance factored
/// by Cholesky (no explicit inverse), and the covariance is kept symmetric. Besides the
/// filter: the non-temporal estimate (each step's evidence with the prior alone, 000 Fig. 8
/// middle) and a Rauch-Tung-Striebel smoother over a recorded episode.
///
/// Fixed maximum sizes (d <= kMaxLinearParams, n <= kMaxUpdateRows): no step allocates.

#include <Eigen/Core>
#include <vector>

#include "estimate/least_squares.h"

namespace adb::estimate {

using ObservationMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxUpdateRows,
                                        kMaxLinearParams>;  // B: n x d
using ObservationVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxUpdateRows, 1>;

/// A Gaussian belief over the context: mean (d) and covariance (d x d).
struct GaussianBelief {
  ParamVector mean;
  ParamMatrix cov;
};

/// The random-walk Kalman filter; one per estimation problem; not thread-safe.
class RandomWalkKalman {
 public:
  /// A d-dimensional context with the prior N(prior.mean, prior.cov) and the transition
  /// covariance `Q` (d x d, symmetric positive semidefinite; zero: a constant context).
  /// @throws std::invalid_argument for d out of 1..kMaxLinearParams, sizes that do not match,
  ///         non-finite values, a prior covariance that is not positive definite or a Q that is
  ///         not positive semidefinite.
  RandomWalkKalman(const GaussianBelief& prior, const Eigen::Ref<const Eigen::MatrixXd>& Q);

  int size() const { return d_; }
  /// Back to the prior.
  void Reset();

  /// One step: predict with the random walk (except before the first update), then update with
  /// the observation `y` = `a` + `B` c + noise of variances `r` (n each; n <= kMaxUpdateRows).
  /// Observations with a non-finite value or a variance that is not positive are skipped
  /// (the prediction still happens). Allocation-free.
  void Step(const Eigen::Ref<const Eigen::VectorXd>& y, const Eigen::Ref<const Eigen::VectorXd>& a,
            const Eigen::Ref<const Eigen::MatrixXd>& B, const Eigen::Ref<const Eigen::VectorXd>& r);

  /// The filtered belief after the last step.
  const GaussianBelief& belief() const { return belief_; }
  long steps() const { return steps_; }
  long skipped() const { return skipped_; }

  /// The posterior of one step's evidence with the prior alone (no temporal model), written
  /// into `out`. Allocation-free.
  void StaticPosterior(const Eigen::Ref<const Eigen::VectorXd>& y,
                       const Eigen::Ref<const Eigen::VectorXd>& a,
                       const Eigen::Ref<const Eigen::MatrixXd>& B,
                       const Eigen::Ref<const Eigen::VectorXd>& r, GaussianBelief* out) const;

 private:
  // the Joseph-form update of `b` with one observation; false if it was skipped
  bool Update(const Eigen::Ref<const Eigen::VectorXd>& y,
              const Eigen::Ref<const Eigen::VectorXd>& a,
              const Eigen::Ref<const Eigen::MatrixXd>& B,
              const Eigen::Ref<const Eigen::VectorXd>& r, GaussianBelief* b) const;

  int d_;
  GaussianBelief prior_, belief_;
  ParamMatrix Q_;
  long steps_ = 0, skipped_ = 0;
};

/// Rauch-Tung-Striebel smoothing of a random-walk filter's recorded beliefs: `filtered[t]` the
/// filtered belief after step t (t = 0..T-1), `Q` the transition covariance; returns the
/// smoothed beliefs (T). Allocates its result; run once after an episode.
std::vector<GaussianBelief> SmoothRandomWalk(const std::vector<GaussianBelief>& filtered,
                                             const Eigen::Ref<const Eigen::MatrixXd>& Q);

}  // namespace adb::estimate
