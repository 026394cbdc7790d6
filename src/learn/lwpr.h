#pragma once

/// @file
/// LWPR, locally weighted projection regression (Vijayakumar, D'Souza & Schaal, Neural
/// Computation 17, 2005): the algorithms over LwprConfig (const), LwprModel (changed only by
/// Update) and LwprWorkspace (per-thread scratch), as style.md §2 sets out.
///
/// Typical use for a 7-output model over 21 inputs:
/// ```
/// LwprConfig config = ParseLwprConfig(json, 21, 7, "lwpr.json", "lwpr");
/// LwprModel model(config);
/// LwprWorkspace ws(model);
/// for (...) Update(config, &model, &ws, x, tau);   // x: 21, tau: 7
/// Predict(model, &ws, x, tau_hat, sigma);           // tau_hat, sigma: 7
/// ```

#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "learn/lwpr_config.h"
#include "learn/lwpr_model.h"
#include "learn/lwpr_workspace.h"

namespace adb::learn {

/// The version of the JSON model format written by LwprModelToJson.
inline constexpr int kLwprFormatVersion = 1;

/// Trains `model` on one sample: updates every field whose activation exceeds w_cutoff, adds a
/// field centred at x when no activation exceeds w_gen (unless the output has max_fields), and
/// prunes the narrower of the two most active fields when both exceed w_prune. Afterwards
/// `ws->yp` holds the updated model's prediction at x and `ws->max_w` the largest activation.
/// Allocates only when a field or a projection is added.
/// @param config  learning parameters; n_in, n_out, diag_only, kernel, w_cutoff, norm_in and
///                norm_out must equal model->config's
/// @param x  raw input (n_in)
/// @param y  raw target (n_out)
/// @return true if the sample was used, false if it was skipped as non-finite
///         (config.nonfinite = "skip"); a skipped sample leaves the model unchanged except for
///         model->n_rejected.
/// @throws std::exception if sizes or the structural configuration differ, or if x or y is
///         non-finite and config.nonfinite is "throw" (the model is then unchanged).
bool Update(const LwprConfig& config, LwprModel* model, LwprWorkspace* ws,
            const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& y);

/// Predicts y at x: per output, the activation-weighted mean of the trustworthy fields above
/// w_cutoff, or 0 where no field is active (so also for a non-finite x). Const on the model;
/// safe from several threads with one workspace each. Does not allocate.
/// @param x  raw input (n_in)
/// @param y  prediction (n_out)
/// @throws std::exception if sizes differ.
void Predict(const LwprModel& model, LwprWorkspace* ws, const Eigen::Ref<const Eigen::VectorXd>& x,
             Eigen::Ref<Eigen::VectorXd> y);

/// As Predict, also writing the predictive standard deviation of each output, in output units:
/// sqrt of the mixture variance (Σ w_k σ_k² + Σ w_k (ŷ_k − ŷ)²) / Σ w_k, where σ_k² is field
/// k's leave-one-out error variance times (1 + w_k sᵀ diag(1/SSs2) s) (the paper's bound);
/// +infinity where no field is active.
/// @param conf  standard deviations (n_out)
void Predict(const LwprModel& model, LwprWorkspace* ws, const Eigen::Ref<const Eigen::VectorXd>& x,
             Eigen::Ref<Eigen::VectorXd> y, Eigen::Ref<Eigen::VectorXd> conf);

/// The model (with its configuration) as JSON: {"format": "adaptbench-lwpr",
/// "format_version": 1, "config": {...}, "outputs": [{"fields": [...]}, ...], ...}. Doubles are
/// written in shortest round-trip form, so LwprModelFromJson restores identical values.
nlohmann::json LwprModelToJson(const LwprModel& model);

/// Reads a model written by LwprModelToJson.
/// @throws std::exception (ConfigError) naming the key path of a missing, malformed or
///         inconsistent entry, or an unsupported format_version.
LwprModel LwprModelFromJson(const nlohmann::json& j, const std::string& file = "");

/// Writes LwprModelToJson(model) to `path` atomically.
/// @throws std::exception if the file cannot be written.
void SaveLwprModel(const LwprModel& model, const std::filesystem::path& path);

/// Reads a model file written by SaveLwprModel.
/// @throws std::exception (ConfigError) naming the file for unreadable or malformed input.
LwprModel LoadLwprModel(const std::filesystem::path& path);

}  // namespace adb::learn
