#pragma once

/// @file
/// `adaptbench learn`: offline evaluation of a learner (LWPR or the sparse GP SPGP) on
/// recorded data.
///
/// ```
/// adaptbench learn --train TRAIN.csv --test TEST.csv --inputs N [--learner lwpr|spgp]
///                  [--config CONFIG.json] [--epochs E] [--seed S] [--save model.json]
/// ```
/// Both CSV files are numeric, comma-separated, one sample per line: the first N columns are
/// inputs, the rest outputs; a first line with no numeric cell is a header and skipped.
///
/// `--learner lwpr` (the default): --config is an LWPR config (lwpr_config.h). The model
/// trains for E epochs (default 1) over the training rows in an order shuffled by seed S
/// (default 0), then predicts the test rows. Unless the configuration sets them, norm_in and
/// norm_out are the training data's standard deviations (1 where a column is constant).
/// Prints one JSON object on stdout:
/// `{"learner": "lwpr", "nmse": [...], "fields": [...], "updates": U, "wall_s": T,
///   "us_per_update": A, "us_per_predict": B, "n_train": ..., "n_test": ..., "n_in": N,
///   "n_out": M}`
/// where nmse[k] is the test MSE of output k over the variance of its test targets (null when
/// the test targets of output k are constant).
///
/// `--learner spgp`: --config is an SPGP config (spgp_config.h; defaults without it); S, when
/// given, replaces its "seed"; --epochs is rejected (a batch learner: the config's
/// "iterations" bounds its optimisation). TrainSpgp trains on all training rows (it
/// normalises inputs and outputs itself), then the test rows are predicted twice, the mean
/// only and then mean and standard deviation. Prints
/// `{"learner": "spgp", "nmse": [...], "log_marginal_likelihood": [...], "iterations": [...],
///   "stop": [...], "n_pseudo": M, "mean_stddev": S, "train_s": T0, "wall_s": T,
///   "us_per_predict": B, "us_per_predict_stddev": C, "n_train": ..., "n_test": ...,
///   "n_in": N, "n_out": M, "config": {...}}`
/// with the per-output log marginal likelihood in the data's units, wall_s = training plus the
/// mean-only predictions, and `config` the SPGP configuration used (seed included).
///
/// --save writes the trained model (LwprModelToJson or SpgpModelToJson).

#include <span>
#include <string>

namespace adb::learn {

/// Runs the command with the arguments after `learn`; returns the exit code (0 on success).
/// @throws std::exception (ConfigError) for bad flags (an unknown --learner, --epochs with
///         spgp), configuration or CSV input (with the file, line and column), which main()
///         reports with exit code 2; (std::invalid_argument) from TrainSpgp for a constant
///         column, (std::runtime_error) when SPGP's factorisation fails (exit code 1).
int RunLearnCommand(std::span<const std::string> args);

}  // namespace adb::learn
