#pragma once

/// @file
/// The configuration of an LWPR learner (Vijayakumar, D'Souza & Schaal 2005), parsed strictly
/// from JSON. Parameter names follow the paper and the reference library so that published
/// settings carry over; `max_fields`, `w_cutoff`, `max_reg`, `scan_bound` and `nonfinite` are
/// adaptbench's own.

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>

namespace adb::learn {

/// The kernel of a receptive field as a function of the squared distance
/// q = (x - c)ᵀ D (x - c).
enum class LwprKernel {
  kGaussian,  ///< w = exp(-q / 2)
  kBiSquare,  ///< w = (1 - q / 4)² for q < 4, else 0
};

/// What Update does with a non-finite input or target.
enum class LwprNonFinite {
  kThrow,  ///< throw std::invalid_argument; the model is unchanged
  kSkip,   ///< skip the sample and count it in LwprModel::n_rejected; the model is unchanged
};

/// All parameters of an LWPR learner. Build one with ParseLwprConfig or DefaultLwprConfig and
/// check it with ValidateLwprConfig; both are done by ParseLwprConfig.
struct LwprConfig {
  int n_in = 1;   ///< input dimension
  int n_out = 1;  ///< output dimension; each output has its own receptive fields

  // receptive fields
  Eigen::MatrixXd init_D;      ///< initial distance metric, SPD (n_in x n_in)
  Eigen::MatrixXd init_alpha;  ///< initial learning rates of M's entries (n_in x n_in)
  bool diag_only = true;       ///< D kept diagonal (only n_in metric entries stored per field)
  bool update_D = true;        ///< adapt D by gradient descent on the penalised LOO cost
  bool meta = false;           ///< meta-learn the learning rates alpha
  double meta_rate = 250.0;    ///< meta learning rate
  double penalty = 1e-6;       ///< smoothness penalty on D (divided by n_in as in the paper)
  double w_gen = 0.1;          ///< new field when no activation exceeds this, in (0, 1)
  double w_prune = 1.0;        ///< prune when two activations exceed this, in (w_gen, 1]
  LwprKernel kernel = LwprKernel::kGaussian;

  // local partial least squares
  double init_lambda = 0.999;     ///< initial forgetting factor, in (0, 1]
  double final_lambda = 0.99999;  ///< final forgetting factor, in (0, 1]
  double tau_lambda = 0.9999;     ///< annealing rate of lambda, in [0, 1]
  double add_threshold = 0.5;     ///< add a projection when the MSE ratio falls below, in (0, 1]
  int n_reg = 2;                  ///< initial number of projections (capped at n_in)
  int max_reg = 0;                ///< most projections per field; 0 means n_in
  double init_S2 = 1e-10;         ///< initial sufficient statistic of each projection's s², > 0

  // normalisation: the learner sees x ./ norm_in and y ./ norm_out
  Eigen::VectorXd norm_in;   ///< input scales, > 0 (n_in)
  Eigen::VectorXd norm_out;  ///< output scales, > 0 (n_out)

  // adaptbench's own
  double w_cutoff = 0.001;  ///< fields at or below this activation are neither updated nor used
  int max_fields = 2000;    ///< cap on fields per output; at the cap no field is created
  bool scan_bound = true;   ///< stop a field's quadratic form once it proves w <= cutoff
  LwprNonFinite nonfinite = LwprNonFinite::kThrow;

  /// The effective projection cap: max_reg, or n_in when max_reg is 0.
  int effective_max_reg() const { return max_reg > 0 ? max_reg : n_in; }
  /// The effective initial projection count: n_reg capped at the projection cap.
  int effective_n_reg() const { return n_reg < effective_max_reg() ? n_reg : effective_max_reg(); }
};

/// The reference library's defaults for `n_in` inputs and `n_out` outputs
/// (init_D = 25 I, init_alpha = 50, w_gen = 0.1, w_prune = 1, diag_only, no meta).
LwprConfig DefaultLwprConfig(int n_in, int n_out);

/// Parses `j` (a JSON object; every key optional, unknown keys rejected) over the defaults for
/// `n_in` inputs and `n_out` outputs, then validates it. `init_D` and `init_alpha` may be a
/// scalar (times I, or in every entry for init_alpha), a vector (the diagonal) or a matrix
/// (an array of rows). `norm_in`/`norm_out` may be a scalar or a vector. `kernel` is
/// "Gaussian" or "BiSquare"; `nonfinite` is "throw" or "skip".
/// @param file  the file name for error messages (may be empty)
/// @param path  the key path of `j` inside its document for error messages, e.g. "lwpr"
/// @throws std::exception (ConfigError) naming the key path of an unknown key, a value of the
///         wrong type or an invalid value.
LwprConfig ParseLwprConfig(const nlohmann::json& j, int n_in, int n_out,
                           const std::string& file = "", const std::string& path = "");

/// Checks every field of `config`.
/// @throws std::exception (ConfigError) naming the offending field and value.
void ValidateLwprConfig(const LwprConfig& config, const std::string& file = "",
                        const std::string& path = "");

/// The configuration as a JSON object that ParseLwprConfig reads back to the same values
/// (matrices as arrays of rows).
nlohmann::json LwprConfigToJson(const LwprConfig& config);

}  // namespace adb::learn
