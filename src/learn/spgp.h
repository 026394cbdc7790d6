#pragma once

/// @file
/// SPGP / FITC, the sparse Gaussian process with M pseudo-inputs of Snelson & Ghahramani
/// ("Sparse Gaussian processes using pseudo-inputs", NIPS 2005): batch training by L-BFGS on
/// the FITC log marginal likelihood with analytic gradients, and constant-time prediction
/// (O(M n_in) for the mean, O(M²) more for the variance) that does not allocate.
///
/// Inputs and outputs are normalised internally (per column, to zero mean and unit standard
/// deviation over the training data); hyperparameters live in those units, predictions are in
/// the data's. Each output is an independent GP with its own hyperparameters and pseudo-inputs.
///
/// Typical use for a 7-output model over 21 inputs (samples as columns):
/// ```
/// SpgpConfig config = ParseSpgpConfig(json, "spgp.json");
/// SpgpModel model = TrainSpgp(config, x, tau);   // x: 21 x N, tau: 7 x N
/// SpgpWorkspace ws(model);                       // one per thread
/// Predict(model, &ws, x_new, tau_hat, sigma);    // tau_hat, sigma: 7
/// ```

#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "learn/spgp_config.h"
#include "learn/spgp_model.h"

namespace adb::learn {

/// The version of the JSON model format written by SpgpModelToJson.
inline constexpr int kSpgpFormatVersion = 1;

/// Trains one independent sparse GP per output (row of `y`) on the samples (columns) of x, y:
/// normalises inputs and outputs, places the pseudo-inputs (config.init), then maximises the
/// FITC log marginal likelihood over log ℓ, log σ_f², log σ_n² and (learn_pseudo_inputs) the
/// pseudo-inputs with L-BFGS, and precomputes what Predict needs. Deterministic: the same data
/// and config give the same model bit for bit.
/// @param x  training inputs, one sample per column (n_in x N)
/// @param y  training targets, one sample per column (n_out x N)
/// @throws std::exception (ConfigError) if config is invalid or N < config.pseudo_inputs;
///         (std::invalid_argument) if the sizes disagree, a sample is non-finite (naming the
///         sample and the row) or an input or output is constant over the training data;
///         (std::runtime_error) if Kmm + jitter is not positive definite at the initial
///         hyperparameters (raise "jitter").
SpgpModel TrainSpgp(const SpgpConfig& config, const Eigen::Ref<const Eigen::MatrixXd>& x,
                    const Eigen::Ref<const Eigen::MatrixXd>& y);

/// Predicts the mean of every output at x: y_mean + y_std .* k(x)ᵀ alpha per output. Const on
/// the model; safe from several threads with one workspace each. Does not allocate.
/// @param x  raw input (n_in)
/// @param mean  predictive means (n_out)
/// @throws std::exception if sizes differ or `ws` was made for another shape of model.
void Predict(const SpgpModel& model, SpgpWorkspace* ws, const Eigen::Ref<const Eigen::VectorXd>& x,
             Eigen::Ref<Eigen::VectorXd> mean);

/// As Predict, also writing the FITC predictive standard deviation of a new noisy observation
/// of each output, in output units: y_std sqrt(σ_f² − kᵀ(Kmm⁻¹ − B⁻¹)k + σ_n²) with
/// B = Kmm + Kmn Λ⁻¹ Knm (the latent part clamped at 0 against rounding). Does not allocate.
/// @param stddev  predictive standard deviations (n_out)
void Predict(const SpgpModel& model, SpgpWorkspace* ws, const Eigen::Ref<const Eigen::VectorXd>& x,
             Eigen::Ref<Eigen::VectorXd> mean, Eigen::Ref<Eigen::VectorXd> stddev);

/// The FITC negative log marginal likelihood −log p(y | x, h) of one output, in the units of
/// `x` and `y` as given (TrainSpgp calls it on normalised data), with Kmm + jitter σ_f² I, and
/// optionally its gradient with respect to every entry of `h`. Exposed for tests and tools.
/// @param x  inputs, one sample per column (n_in x N)
/// @param y  targets (N)
/// @param gradient  if not null, set to ∂(−log p)/∂h, entry by entry (same shapes as h)
/// @throws std::exception (std::runtime_error) if a factorisation fails or the result is not
///         finite, (std::invalid_argument) if sizes disagree.
double SpgpNegLogMarginalLikelihood(const SpgpHyperparameters& h,
                                    const Eigen::Ref<const Eigen::MatrixXd>& x,
                                    const Eigen::Ref<const Eigen::VectorXd>& y, double jitter,
                                    SpgpHyperparameters* gradient = nullptr);

/// The model as JSON: {"format": "adaptbench-spgp", "format_version": 1, "config": {...},
/// normalisation, and per output the hyperparameters, the fit diagnostics and the precomputed
/// prediction terms}. Doubles are written in shortest round-trip form, so SpgpModelFromJson
/// restores a model that predicts identically.
nlohmann::json SpgpModelToJson(const SpgpModel& model);

/// Reads a model written by SpgpModelToJson.
/// @throws std::exception (ConfigError) naming the key path of a missing, malformed or
///         inconsistent entry, or an unsupported format_version.
SpgpModel SpgpModelFromJson(const nlohmann::json& j, const std::string& file = "");

/// Writes SpgpModelToJson(model) to `path` atomically.
/// @throws std::exception if the file cannot be written.
void SaveSpgpModel(const SpgpModel& model, const std::filesystem::path& path);

/// Reads a model file written by SaveSpgpModel.
/// @throws std::exception (ConfigError) naming the file for unreadable or malformed input.
SpgpModel LoadSpgpModel(const std::filesystem::path& path);

}  // namespace adb::learn
