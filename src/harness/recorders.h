#pragma once

/// @file
/// What the test episode records, step by step: a list of EpisodeRecorders that the episode
/// drives (episode.cc). Each sees every step's StepRecord before the plant advances, is told
/// when the step completed without diverging, and writes its part of the CellOutcome at the
/// end. A new recorder (e.g. of a method's continuous estimates against the schedule's truth)
/// is one class here and one line in MakeRecorders; the episode's stages do not change.
///
/// OnStep runs every control step: recorders must not allocate there, except at decimated
/// series points.

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "harness/cell.h"
#include "harness/episode_settings.h"
#include "harness/episode_step.h"
#include "harness/estimate_truth.h"
#include "harness/load_schedule.h"
#include "harness/method.h"
#include "harness/metrics.h"
#include "harness/snapshots.h"
#include "harness/trajectory.h"
#include "sim/dynamics.h"

namespace adb::harness {

/// One step of the test episode as the recorders see it.
struct StepRecord {
  const StepState* step = nullptr;         // measured, commanded and true state of the step
  const Method* method = nullptr;          // after it observed the step's sample
  const LoadSchedule* schedule = nullptr;  // the true load during the step
  bool load_changed = false;   // the payloads changed before this step (and at the first)
  bool load_switched = false;  // ... at a switch between contexts (not the first load)
  /// For a completed sample: held out from learning, and then the method's prediction of its
  /// torque (when it has a torque model).
  bool held_out = false;
  bool predicted = false;
  const Eigen::VectorXd* prediction = nullptr;
  int sample_context = -1;                       // the true context the sample was measured under
  const Eigen::VectorXd* joint_error = nullptr;  // q - q_des of the true angles (nq)
  double task_error = -1.0;   // end-effector position error [m]; negative: no task path
  bool series_point = false;  // a point of the decimated time series
};

/// How the test episode ended, for the recorders' Finish.
struct EpisodeEnd {
  long steps_run = 0;  // control steps that ran (all of them unless it diverged)
  bool diverged = false;
  const VectorUpTo7d* q = nullptr;  // the plant's final joint positions
  /// The method's offline context estimates over the episode, read once.
  std::vector<OfflineContextEstimate> offline;
  /// The method's offline continuous estimates over the episode, read once.
  std::vector<OfflineEstimate> offline_estimates;
};

/// A recorder the test episode drives.
class EpisodeRecorder {
 public:
  virtual ~EpisodeRecorder() = default;
  /// Every step, after the method observed the step's sample, before the plant advances.
  virtual void OnStep(const StepRecord& record) = 0;
  /// The step's plant update completed without diverging.
  virtual void OnStepCompleted(const StepRecord& /*record*/) {}
  /// Writes the recorder's part of `outcome`: keys of `metrics` and `series`, and summary
  /// scalars into `metrics["summary"]` (they take precedence over SummaryScalars').
  virtual void Finish(const EpisodeEnd& end, CellOutcome* outcome) = 0;
};

/// Per-iteration metrics (metrics.h): metrics["per_iteration"].
class IterationRecorder final : public EpisodeRecorder {
 public:
  IterationRecorder(int nq, long period_steps);
  void OnStep(const StepRecord& record) override;
  void OnStepCompleted(const StepRecord& record) override;
  void Finish(const EpisodeEnd& end, CellOutcome* outcome) override;

 private:
  IterationAccumulator acc_;
  long period_steps_;
  nlohmann::json per_iteration_ = nlohmann::json::array();
};

/// The decimated time series for the report: outcome->series.
class SeriesRecorder final : public EpisodeRecorder {
 public:
  SeriesRecorder(int nq, bool task, double dt);
  void OnStep(const StepRecord& record) override;
  void Finish(const EpisodeEnd& end, CellOutcome* outcome) override;

 private:
  int nq_;
  bool task_;
  double dt_;
  std::vector<double> t_, err_, task_err_, mass_;
  std::vector<int> context_, est_context_;
  std::vector<std::vector<double>> q_, q_des_, ff_, fb_, posterior_;
  std::vector<long> step_;
};

/// Adaptation after load switches: per-bin mean squared joint error and the segments between
/// switches, scored by the adaptation-time rule: metrics["segments"].
class AdaptationRecorder final : public EpisodeRecorder {
 public:
  AdaptationRecorder(const EpisodeSettings& settings, int nq, long period_steps, long total_steps);
  void OnStep(const StepRecord& record) override;
  void Finish(const EpisodeEnd& end, CellOutcome* outcome) override;

 private:
  struct Segment {
    double start;
    int context;
    std::string name;
    long first_bin;
  };
  static constexpr double kBin = 0.01;  // [s]
  int nq_;
  double window_;  // [s]
  double factor_, delta_;
  long bin_steps_;
  std::vector<double> bin_mse_;
  double bin_sum_ = 0.0;
  long bin_count_ = 0;
  std::vector<Segment> segments_;
};

/// Discrete context estimates, online and offline, and the separation of unlabeled training
/// data: metrics["context"], metrics["separation"] and their summary scalars.
class ContextRecorder final : public EpisodeRecorder {
 public:
  /// `separation_truth`: the true context of every unlabeled training sample.
  ContextRecorder(const LoadSchedule& schedule, const Method& method,
                  std::vector<int> separation_truth, long total_steps);
  void OnStep(const StepRecord& record) override;
  void Finish(const EpisodeEnd& end, CellOutcome* outcome) override;

 private:
  bool discrete_;
  ContextRecord contexts_;
  const Method& method_;
};

/// A method's continuous estimates (method.h, EstimatedQuantity) against their truth from the
/// load schedule, recorded at every step of the test episode (the full-rate values feed the
/// metrics, estimate_metrics.h) and at the series points:
/// - series["estimates"][name] = {"unit", "estimate": [...], "truth": [...] (null for values
///   without truth)}, one entry per flattened value (`name` or `name[j]` for vectors);
/// - metrics["estimates"] = {"quantities": [{name, unit, kind, ...per value scores}],
///   "load_param_nmse.<param>": {"sq_error", "truth"} for stationary truths (the components of
///   the across-trials nMSE, metric_registry.h)};
/// - summary scalars `mass_nmse`, `mass_nmse_<offline>`, `load_param_nmse.<param>` and
///   `estimate_settling_time`, and `physically_consistent` (the share of test steps whose body
///   estimate, Method::ReadLoadBody, is physically consistent) for methods that estimate a body.
/// Nothing is written for a method that declares no quantities.
class EstimateRecorder final : public EpisodeRecorder {
 public:
  /// `settle_time`: the window at the start of the test episode left out of the load-parameter
  /// scores [s].
  EstimateRecorder(const sim::ArmModel& arm, const Method& method, long total_steps,
                   double settle_time);
  void OnStep(const StepRecord& record) override;
  void Finish(const EpisodeEnd& end, CellOutcome* outcome) override;

  /// The tolerance band of the settling time: within this share of the truth's jump.
  static constexpr double kSettlingRelative = 0.05;

 private:
  EstimateTruth truth_;
  double settle_time_;
  int m_;                           // flattened values
  std::vector<std::string> names_;  // per flattened value
  Eigen::VectorXd values_, truth_now_;
  // full rate: per step, m_ values each (row-major by step)
  std::vector<double> t_, est_, tru_;
  // the body the estimate implies (Method::ReadLoadBody), per step: consistent or not
  bool has_body_ = false;
  Eigen::VectorXd body_;
  long body_steps_ = 0, consistent_steps_ = 0;
  // series points
  std::vector<double> series_t_;
  std::vector<std::vector<double>> series_est_, series_tru_;
};

/// Snapshots: plant states captured at chosen moments (snapshots.h), drawn after the episode.
/// Capturing only reads the plant, so the episode's numbers are the same with and without it.
class SnapshotRecorder final : public EpisodeRecorder {
 public:
  SnapshotRecorder(const SnapshotSettings& settings, const sim::ArmModel& arm,
                   const Trajectory& trajectory, double dt, long learning_end_step);
  void OnStep(const StepRecord& record) override;
  void Finish(const EpisodeEnd& end, CellOutcome* outcome) override;
  /// The frames captured (after Finish: with the final state).
  const std::vector<SnapshotFrame>& frames() const { return frames_; }

 private:
  void Take(const char* label, long k, int iteration, const VectorUpTo7d& q,
            const std::vector<sim::Payload>& payloads);

  const SnapshotSettings& settings_;
  const sim::ArmModel& arm_;
  mutable sim::DynamicsData dyn_;
  double dt_;
  long period_steps_, trail_every_, learning_end_step_;
  int switch_shots_ = 0;
  const LoadSchedule* schedule_ = nullptr;
  std::vector<SnapshotFrame> frames_;
  std::vector<Eigen::Vector3d> desired_path_, actual_path_;
  std::vector<long> actual_steps_;
};

}  // namespace adb::harness
