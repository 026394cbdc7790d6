#pragma once

/// @file
/// The scores of a method's continuous estimates against their truth, as pure functions of
/// time series (robot-agnostic: the series come from the episode's recorders, the truth from
/// the load schedule):
///
/// - **mass_nmse** (per cell): over the test episode, the mean squared error of the payload
///   mass estimate over the variance of the true mass (paper 000, section IV); null when the
///   true mass does not vary (a static load). EstimateNmse.
/// - **load_param_nmse.<param>** (per parameter): per cell, the time average of the squared
///   error (estimate - truth)^2 after a settling window, and the time-averaged truth
///   (ScoreLoadParam). A group of cells (the seeds: trials with random loads) reduces them to
///   paper 001's nMSE across trials, sum err^2 / sum (pi - mean pi)^2 (AcrossTrialsNmse). For a
///   truth that varies within the cell (a non-stationary schedule), the cell's own nMSE over
///   its time series after the window is given too (ScoreLoadParam's `nmse`).
/// - **estimate_settling_time** (per switch of the truth): the time after the switch from
///   which the estimate stays within a tolerance band around the new truth until the next
///   switch; censored when it is outside the band at the end (EstimateSettlingTimes).
///
/// Non-finite estimates propagate (a NaN estimate gives a NaN error, never a silent score).

#include <optional>
#include <span>
#include <vector>

namespace adb::harness {

/// mean((estimate - truth)^2) / var(truth) over the samples, the variance about the truth's
/// mean over the same samples (1/N). 0 when the estimate is the truth; 1 + (c - mean)^2 / var
/// for a constant estimate c. Null when there are no samples or the truth is constant.
/// @throws std::exception if the two series differ in length.
std::optional<double> EstimateNmse(std::span<const double> estimate, std::span<const double> truth);

/// The per-cell components of load_param_nmse for one parameter.
struct LoadParamScore {
  long samples = 0;             // samples in the window (t >= t[0] + settle_time)
  double squared_error = 0.0;   // time average of (estimate - truth)^2 over the window
  double truth = 0.0;           // time average of the truth over the window
  double truth_variance = 0.0;  // variance of the truth over the window (0: stationary)
  /// squared_error / truth_variance: the nMSE over the cell's own time series, for a truth
  /// that varies within the cell; null when it does not (or the window is empty).
  std::optional<double> nmse;
};

/// Scores one parameter's estimate against its truth over the samples at times
/// `t` >= t[0] + `settle_time` [s]. With no sample in the window, `samples` is 0 and the
/// averages are NaN.
/// @throws std::exception if the series differ in length or settle_time is negative.
LoadParamScore ScoreLoadParam(std::span<const double> t, std::span<const double> estimate,
                              std::span<const double> truth, double settle_time);

/// Paper 001's nMSE across trials: sum_i squared_error_i / sum_i (truth_i - mean truth)^2 over
/// the cells of a group (one per seed), with the components of ScoreLoadParam. Null when the
/// group has fewer than two trials or the truths do not vary across them.
/// @throws std::exception if the two lists differ in length.
std::optional<double> AcrossTrialsNmse(std::span<const double> squared_errors,
                                       std::span<const double> truths);

/// The tolerance band of the settling time: the estimate is settled when
/// |estimate - truth| <= max(absolute, relative * |truth jump|).
struct SettlingBand {
  double absolute = 0.0;   // in the quantity's unit
  double relative = 0.02;  // of the jump of the truth at the switch
};

/// The estimate's settling after one switch of the truth.
struct SettlingTime {
  double switch_time = 0.0;  // time of the first sample under the new truth [s]
  double time = 0.0;         // from the switch until settled [s]; when censored, until the
                             // segment's last sample
  bool censored = false;     // outside the band at the segment's last sample
};

/// Settling times after every switch of `truth` (a sample whose truth differs from the
/// previous one's starts a segment; the series' start is not a switch): the time from the
/// switch to the first sample from which the estimate stays within `band` of the new truth up
/// to the segment's last sample.
/// @throws std::exception if the series differ in length or the band is negative.
std::vector<SettlingTime> EstimateSettlingTimes(std::span<const double> t,
                                                std::span<const double> estimate,
                                                std::span<const double> truth,
                                                const SettlingBand& band);

}  // namespace adb::harness
