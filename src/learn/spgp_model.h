#pragma once

/// @file
/// A trained SPGP / FITC model (immutable once TrainSpgp returns it) and the per-thread
/// workspace of its Predict (style.md §2). Each output is an independent sparse GP with its own
/// hyperparameters and pseudo-inputs; the outputs share only the input normalisation.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "learn/spgp_config.h"

namespace adb::learn {

/// The hyperparameters of one output's sparse GP, in normalised units (inputs and the output
/// standardised over the training data). The kernel is the ARD squared exponential
/// k(x, x') = σ_f² exp(-½ Σ_j (x_j − x'_j)² / ℓ_j²); the likelihood Gaussian with variance σ_n².
struct SpgpHyperparameters {
  Eigen::VectorXd log_length_scale;  ///< log ℓ_j (n_in)
  double log_signal_variance = 0.0;  ///< log σ_f²
  double log_noise_variance = 0.0;   ///< log σ_n²
  Eigen::MatrixXd pseudo_inputs;     ///< one pseudo-input per column (n_in x M)

  int n_in() const { return static_cast<int>(log_length_scale.size()); }
  int n_pseudo() const { return static_cast<int>(pseudo_inputs.cols()); }
};

/// How the training of one output went.
struct SpgpFitInfo {
  /// log p(y | X, θ) at the initial and the final hyperparameters, in the units of the data
  /// (the normalised likelihood minus N log s_y for the output's scale s_y) [nats]
  double initial_log_marginal_likelihood = 0.0;
  double log_marginal_likelihood = 0.0;
  int iterations = 0;    ///< L-BFGS iterations completed
  int evaluations = 0;   ///< likelihood-and-gradient evaluations
  double train_s = 0.0;  ///< wall time of this output's training [s]
  /// "converged", "max_iterations", "not_optimised" (iterations = 0) or "stopped: <reason>"
  /// when the line search gave up (the best point seen is kept).
  std::string stop;
};

/// One output's sparse GP with what Predict needs precomputed (normalised units throughout).
struct SpgpOutputModel {
  SpgpHyperparameters hyper;             ///< the learned hyperparameters
  Eigen::VectorXd inv_length_scale;      ///< 1 / ℓ (n_in)
  Eigen::MatrixXd scaled_pseudo_inputs;  ///< pseudo-inputs ./ ℓ, per column (n_in x M)
  double signal_variance = 1.0;          ///< σ_f²
  double noise_variance = 1.0;           ///< σ_n²
  /// The predictive mean is k(x)ᵀ alpha, alpha = (Kmm + Kmn Λ⁻¹ Knm)⁻¹ Kmn Λ⁻¹ y (M)
  Eigen::VectorXd alpha;
  /// Lower Cholesky factor L of Kmm + jitter σ_f² I (M x M)
  Eigen::MatrixXd chol_kmm;
  /// Lower Cholesky factor of I + V Λ⁻¹ Vᵀ with V = L⁻¹ Kmn (M x M)
  Eigen::MatrixXd chol_a;
  SpgpFitInfo fit;  ///< training diagnostics
};

/// A trained SPGP model over n_in inputs and n_out outputs.
struct SpgpModel {
  SpgpConfig config;                 ///< the configuration it was trained with
  int n_in = 0;                      ///< input dimension
  int n_out = 0;                     ///< output dimension
  long n_train = 0;                  ///< training samples
  Eigen::VectorXd x_mean, x_std;     ///< input normalisation: xn = (x − x_mean) ./ x_std (n_in)
  Eigen::VectorXd y_mean, y_std;     ///< output normalisation: y = y_mean + y_std .* yn (n_out)
  std::vector<SpgpOutputModel> out;  ///< one independent sparse GP per output (n_out)

  /// M, the number of pseudo-inputs of every output.
  int n_pseudo() const { return out.empty() ? 0 : out.front().hyper.n_pseudo(); }
};

/// Scratch of SPGP's Predict for one thread, sized once from the model.
class SpgpWorkspace {
 public:
  /// Scratch sized for `model` (its n_in, n_out and M).
  explicit SpgpWorkspace(const SpgpModel& model)
      : xn(model.n_in),
        xs(model.n_in),
        k(model.n_pseudo()),
        w(model.n_pseudo()),
        n_out_(model.n_out) {}

  int n_in() const { return static_cast<int>(xn.size()); }
  int n_out() const { return n_out_; }
  int n_pseudo() const { return static_cast<int>(k.size()); }

  Eigen::VectorXd xn;  ///< normalised input (n_in)
  Eigen::VectorXd xs;  ///< normalised input ./ ℓ of the current output (n_in)
  Eigen::VectorXd k;   ///< kernel between x and the pseudo-inputs (M)
  Eigen::VectorXd w;   ///< triangular solves of the variance (M)

 private:
  int n_out_;
};

}  // namespace adb::learn
