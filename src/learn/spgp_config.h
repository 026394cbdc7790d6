#pragma once

/// @file
/// The configuration of a sparse Gaussian process learner, SPGP / FITC (Snelson & Ghahramani,
/// "Sparse Gaussian processes using pseudo-inputs", NIPS 2005), parsed strictly from JSON.
/// It does not depend on the data's dimensions: TrainSpgp checks it against the data.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace adb::learn {

/// How the pseudo-inputs start before the optimisation.
enum class SpgpInit {
  kRandom,  ///< a seeded random subset of M distinct training samples
  kKmeans,  ///< the centres of seeded k-means (k-means++ seeding, then Lloyd iterations)
};

/// All parameters of an SPGP learner. Build one with ParseSpgpConfig (which also validates) or
/// take the defaults and check them with ValidateSpgpConfig.
///
/// Every variance and length scale is in the *normalised* units the learner works in: inputs
/// and outputs are each shifted and scaled to zero mean and unit standard deviation over the
/// training data (per column), so "init_noise_variance": 0.1 is a tenth of each output's
/// variance and "init_length_scale": 1 is one standard deviation of each input.
struct SpgpConfig {
  int pseudo_inputs = 100;            ///< M, the number of pseudo-inputs per output, >= 1
  int iterations = 200;               ///< most L-BFGS iterations per output; 0: no optimisation
  std::uint64_t seed = 0;             ///< seeds the initialisation (each output its own stream)
  SpgpInit init = SpgpInit::kRandom;  ///< how the pseudo-inputs start
  /// Added to the diagonal of Kmm, relative to the signal variance: Kmm + jitter σ_f² I. >= 0.
  double jitter = 1e-6;
  /// Initial length scale of every input; unset: sqrt(n_in), so that the typical squared
  /// scaled distance between two samples is about 2 whatever the input dimension. > 0.
  std::optional<double> init_length_scale;
  double init_signal_variance = 1.0;  ///< initial σ_f², > 0
  double init_noise_variance = 0.1;   ///< initial σ_n², > 0
  /// L-BFGS stops when the gradient norm of the negative log marginal likelihood per training
  /// sample falls to this (LBFGSpp's epsilon). >= 0.
  double gradient_tolerance = 1e-5;
  bool learn_pseudo_inputs = true;  ///< optimise the pseudo-inputs (else only the kernel's)
  int kmeans_iterations = 25;       ///< Lloyd iterations of "init": "kmeans", >= 0
};

/// Parses `j` (a JSON object; every key optional, unknown keys rejected) over the defaults,
/// then validates it. Keys: pseudo_inputs, iterations, seed, init ("random" or "kmeans"),
/// jitter, init_length_scale (a number or "auto"), init_signal_variance,
/// init_noise_variance, gradient_tolerance, learn_pseudo_inputs, kmeans_iterations.
/// @param file  the file name for error messages (may be empty)
/// @param path  the key path of `j` inside its document for error messages (may be empty)
/// @throws std::exception (ConfigError) naming the key path of an unknown key, a value of the
///         wrong type or an invalid value.
SpgpConfig ParseSpgpConfig(const nlohmann::json& j, const std::string& file = "",
                           const std::string& path = "");

/// Checks every field of `config`.
/// @throws std::exception (ConfigError) naming the offending field and value.
void ValidateSpgpConfig(const SpgpConfig& config, const std::string& file = "",
                        const std::string& path = "");

/// The configuration as a JSON object that ParseSpgpConfig reads back to the same values.
nlohmann::json SpgpConfigToJson(const SpgpConfig& config);

}  // namespace adb::learn
