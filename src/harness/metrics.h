#pragma once

/// @file
/// The metrics of an episode, defined once here (the README and the result schema describe the
/// same definitions):
///
/// - **nmse** (per joint, per iteration): mean squared error of the method's predicted torque on
///   the held-out samples (every second sample; never trained on) over the variance of the true
///   applied torque on those samples. Dimensionless; 0 is perfect, 1 is as good as predicting the
///   mean. Null for methods without a torque model.
/// - **feedback_ratio** (per joint, per iteration): sum |tau_fb| / sum (|tau_ff| + |tau_fb|)
///   over the iteration: the share of error-correcting feedback in the command (1 under pure PD).
/// - **tracking_error** (per joint, per iteration): mean squared joint-angle error
///   (q - q_des)^2 of the true joint angles [rad^2].
/// - **task_space_error** (per iteration, task-space trajectories): mean end-effector position
///   error |p - p_des| [m].
/// - **adaptation_time** (per load switch; recovery): the time after the switch from which the
///   windowed RMS joint tracking error e(t) [rad] stays within the band
///   e(t) <= adaptation_factor * e_before + adaptation_delta to the end of the segment, e_before
///   being the method's own settled error *before* the switch: the median windowed RMS over the
///   previous segment's last quarter (defaults: factor 1.2, delta 0.001 rad, an absolute floor
///   in the same unit as e, rad RMS). 0 when the error never leaves the band. A method whose
///   error is outside the band at the end of the segment never returned: the switch is censored
///   and its time is T, the segment's observed length after the switch (shown "> T s"), never
///   0 and never dropped. A switch has no adaptation time when there is no settled "before"
///   (the first segment, or a previous segment shorter than four windows: `before` null with
///   `before_reason`) or when the segment after it is shorter than one window (the windowed
///   error would still hold pre-switch samples: `adaptation_reason`).
/// - **settling_time** (per load switch): the time after the switch from which the windowed
///   RMS error stays below factor * e_inf + delta for the rest of the segment, e_inf being the
///   median of that error over the segment's *own* last quarter [s]: how fast the error settles
///   to whatever level it ends at (a method that settles at a worse level settles quickly);
///   censored (and flagged) when it never does or the segment is shorter than four windows.
/// - **switch_error_ratio** (per load switch): the segment's own settled error (median windowed
///   RMS over its last quarter) over e_before: how much worse (> 1) or better (< 1) the method
///   tracks after the change. Null without a settled "before" or for a segment shorter than four
///   windows.
///
///   The window of these rules is one trajectory period unless the episode sets
///   `adaptation_window`: over a period the RMS error of a settled run is constant, while a
///   shorter window ripples with the trajectory's phase and crosses any median-based threshold
///   every period.
///
/// - **context_accuracy** (per cell, discrete load schedules, methods that estimate a context):
///   the share of the test episode's observed samples whose online context estimate (after the
///   sample) equals the true context under which the sample was measured. Also
///   **context_accuracy_smoothed** and **context_accuracy_viterbi** for offline estimates over
///   the recorded episode (forward-backward smoothing, Viterbi alignment), with a confusion
///   matrix each (rows: true contexts, columns: estimates).
/// - **separation_accuracy** (per separation iteration, methods that separate unlabeled data):
///   the share of the unlabeled training samples whose assigned label, matched to the true
///   contexts by the best one-to-one permutation, is right. The context estimates of such a
///   method are read through the last iteration's matching.
///
/// Summary scalars per cell (what summary.json aggregates over seeds): the last iteration's value
/// averaged over joints; adaptation_time the mean over the recovered (uncensored) switches,
/// adaptation_recovered the share of the switches with a settled "before" that recovered,
/// adaptation_censored the number that did not and adaptation_censored_at the shortest observed
/// length T of those ("> T s"); settling_time the mean over the uncensored
/// switches by the settling rule, settling_censored the number censored by it;
/// switch_error_ratio the geometric mean over the switches that have one; the context
/// accuracies as defined; the separation accuracy of the last iteration.

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace adb::harness {

/// Accumulates one iteration's sums; allocation-free per step.
class IterationAccumulator {
 public:
  explicit IterationAccumulator(int nq);
  void Reset();

  /// One control step: joint error q - q_des (true angles), the command split, the task-space
  /// error norm (or a negative value when there is none).
  void AddStep(const Eigen::Ref<const Eigen::VectorXd>& joint_error,
               const Eigen::Ref<const Eigen::VectorXd>& tau_ff,
               const Eigen::Ref<const Eigen::VectorXd>& tau_fb, double task_error);

  /// One held-out sample: the method's prediction and the true applied torque.
  void AddHeldOut(const Eigen::Ref<const Eigen::VectorXd>& predicted,
                  const Eigen::Ref<const Eigen::VectorXd>& truth);

  /// The iteration's record: {"iteration", "steps", "nmse": [..]|null, "feedback_ratio": [..],
  /// "tracking_error": [..], "task_space_error": x|null, "held_out": n}.
  nlohmann::json Finish(int iteration) const;

  long steps() const { return steps_; }

 private:
  int nq_;
  long steps_ = 0, held_out_ = 0, task_steps_ = 0;
  Eigen::VectorXd err2_, ff_abs_, fb_abs_;
  Eigen::VectorXd pred_err2_, y_sum_, y_sum2_;
  double task_err_sum_ = 0.0;
};

/// The result of the settling-time rule for one segment after a switch.
struct SettlingResult {
  double time = 0.0;     // [s] after the switch (the segment length when censored)
  bool censored = true;  // never settled, or too short to tell
  double e_inf = 0.0;    // the settled error level used [rad]
};

/// Applies the settling-time rule to a windowed RMS error series `e` sampled every `step`
/// seconds from the switch on. Segments shorter than four windows are censored.
SettlingResult ErrorSettlingTime(const std::vector<double>& e, double step, double window,
                                 double factor, double delta);

/// The settled level of a windowed RMS error series sampled every `step` seconds: the median
/// over its last quarter [rad]; nullopt when the series is shorter than four windows (too
/// short to have settled).
std::optional<double> SettledLevel(const std::vector<double>& e, double step, double window);

/// The result of the adaptation-time (recovery) rule for one segment after a switch.
struct AdaptationResult {
  double time = 0.0;       // [s] after the switch; T (the observed length) when censored
  bool censored = true;    // the error was outside the band at the end of the segment
  double threshold = 0.0;  // the band's upper edge factor * e_before + delta [rad]
};

/// Applies the adaptation-time rule to a windowed RMS error series `e` sampled every `step`
/// seconds from the switch on, against the settled error `e_before` [rad] of the segment
/// before the switch: the time from which e stays <= factor * e_before + delta to the end.
/// `e` must not be empty.
AdaptationResult AdaptationTime(const std::vector<double>& e, double step, double e_before,
                                double factor, double delta);

/// A causal moving RMS over `window_bins` bins of per-bin mean squared errors.
std::vector<double> WindowedRms(const std::vector<double>& bin_mse, int window_bins);

/// The per-cell summary scalars from per-iteration records and segment records.
nlohmann::json SummaryScalars(const nlohmann::json& per_iteration, const nlohmann::json& segments);

/// What an episode recorded about discrete contexts, for ContextMetrics.
struct ContextRecord {
  std::vector<std::string> names;  // the true contexts (K)
  std::vector<int> truth;          // true context per observed sample of the test episode
  std::vector<int> online;         // the online estimate after each of them (-1: none)
  std::vector<std::pair<std::string, std::vector<int>>> offline;  // named offline estimates
  std::vector<int> separation_truth;         // true context per unlabeled training sample
  std::vector<std::vector<int>> separation;  // labels per separation iteration
};

/// The context metrics of `record`: sets summary["context_accuracy"],
/// ["context_accuracy_<name>"] and ["separation_accuracy"] (null where they do not apply) and
/// returns {"context": {"names", "matching", "accuracy", "confusion", "<name>": {"accuracy",
/// "confusion"}} | null, "separation": {"accuracy": [per iteration], "confusion", "matching",
/// "samples"} | null}.
nlohmann::json ContextMetrics(const ContextRecord& record, nlohmann::json* summary);

}  // namespace adb::harness
