#pragma once

/// @file
/// `adaptbench learn`: offline evaluation of LWPR on recorded data.
///
/// ```
/// adaptbench learn --train TRAIN.csv --test TEST.csv --inputs N [--config lwpr.json]
///                  [--epochs E] [--seed S] [--save model.json]
/// ```
/// Both CSV files are numeric, comma-separated, one sample per line: the first N columns are
/// inputs, the rest outputs; a first line with no numeric cell is a header and skipped. The
/// model trains for E epochs (default 1) over the training rows in an order shuffled by seed S
/// (default 0), then predicts the test rows. Unless the configuration sets them, norm_in and
/// norm_out are the training data's standard deviations (1 where a column is constant). Prints
/// one JSON object on stdout:
/// `{"nmse": [...], "fields": [...], "updates": U, "wall_s": T, "us_per_update": A,
///   "us_per_predict": B, "n_train": ..., "n_test": ..., "n_in": N, "n_out": M}`
/// where nmse[k] is the test MSE of output k over the variance of its test targets.

#include <span>
#include <string>

namespace adb::learn {

/// Runs the command with the arguments after `learn`; returns the exit code (0 on success).
/// @throws std::exception (ConfigError) for bad flags, configuration or CSV input (with the
///         file, line and column), which main() reports with exit code 2.
int RunLearnCommand(std::span<const std::string> args);

}  // namespace adb::learn
