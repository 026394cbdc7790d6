#include "harness/recorders.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace adb::harness {

using nlohmann::json;

// ---------------------------------------------------------------------------------------------
// IterationRecorder

IterationRecorder::IterationRecorder(int nq, long period_steps)
    : acc_(nq), period_steps_(period_steps) {}

void IterationRecorder::OnStep(const StepRecord& r) {
  if (r.predicted && r.held_out) acc_.AddHeldOut(*r.prediction, *r.step->sample_torque);
  acc_.AddStep(*r.joint_error, r.step->command->tau_ff, r.step->command->tau_fb, r.task_error);
}

void IterationRecorder::OnStepCompleted(const StepRecord& r) {
  if ((r.step->k + 1) % period_steps_ == 0) {
    per_iteration_.push_back(acc_.Finish(r.step->iteration));
    acc_.Reset();
  }
}

void IterationRecorder::Finish(const EpisodeEnd& /*end*/, CellOutcome* outcome) {
  outcome->metrics["per_iteration"] = per_iteration_;
}

// ---------------------------------------------------------------------------------------------
// SeriesRecorder

SeriesRecorder::SeriesRecorder(int nq, bool task, double dt) : nq_(nq), task_(task), dt_(dt) {
  for (auto* v : {&q_, &q_des_, &ff_, &fb_}) v->assign(nq, {});
}

void SeriesRecorder::OnStep(const StepRecord& r) {
  if (!r.series_point) return;
  const StepState& s = *r.step;
  const Estimates est = r.method->CurrentEstimates();
  t_.push_back(s.t);
  for (int i = 0; i < nq_; ++i) {
    q_[i].push_back((*s.q)[i]);
    q_des_[i].push_back((*s.q_des)[i]);
    ff_[i].push_back(s.command->tau_ff[i]);
    fb_[i].push_back(s.command->tau_fb[i]);
  }
  err_.push_back(std::sqrt(r.joint_error->squaredNorm() / nq_));
  if (task_) task_err_.push_back(r.task_error);
  mass_.push_back(r.schedule->mass());
  context_.push_back(r.schedule->context());
  est_context_.push_back(est.context);
  if (!est.load.empty()) est_load_.push_back(est.load);
  if (!est.posterior.empty()) posterior_.push_back(est.posterior);
  step_.push_back(std::lround(s.t / dt_));
}

void SeriesRecorder::Finish(const EpisodeEnd& end, CellOutcome* outcome) {
  json s = {{"t", t_}, {"q", q_}, {"q_des", q_des_}, {"tau_ff", ff_}, {"tau_fb", fb_},
            {"tracking_error_rms", err_}, {"payload_mass", mass_}, {"context", context_}};
  if (task_) s["task_space_error"] = task_err_;
  bool any_est = false;
  for (const int c : est_context_) any_est |= c >= 0;
  if (any_est) s["estimated_context"] = est_context_;
  if (!est_load_.empty()) s["estimated_load"] = est_load_;
  if (!posterior_.empty() && posterior_.size() == t_.size()) s["posterior"] = posterior_;
  // offline estimates at the recorded points: the estimate of the sample completed at step k
  // is entry k - 1 (the first step completes none)
  for (const OfflineContextEstimate& o : end.offline) {
    std::vector<int> v;
    for (const long k : step_) {
      v.push_back(k >= 1 && k - 1 < static_cast<long>(o.context.size()) ? o.context[k - 1] : -1);
    }
    s[o.name + "_context"] = v;
  }
  for (auto& [key, value] : s.items()) outcome->series[key] = std::move(value);
}

// ---------------------------------------------------------------------------------------------
// AdaptationRecorder

AdaptationRecorder::AdaptationRecorder(const EpisodeSettings& settings, int nq,
                                       long period_steps, long total_steps)
    // the window of the adaptation rule: given, or one trajectory period, over which the RMS
    // error of a settled run is constant (a shorter window ripples with the trajectory's phase)
    : nq_(nq),
      window_(settings.adaptation_window ? *settings.adaptation_window
                                         : period_steps * settings.dt),
      factor_(settings.adaptation_factor),
      delta_(settings.adaptation_delta),
      bin_steps_(std::max<long>(1, std::lround(kBin / settings.dt))) {
  bin_mse_.reserve(static_cast<std::size_t>(total_steps / bin_steps_ + 1));
}

void AdaptationRecorder::OnStep(const StepRecord& r) {
  const LoadSchedule& schedule = *r.schedule;
  if (r.load_changed && (schedule.switches() || segments_.empty())) {
    segments_.push_back(Segment{
        r.step->t, schedule.context(),
        schedule.context() >= 0 ? schedule.context_name(schedule.context()) : "continuous",
        static_cast<long>(bin_mse_.size())});
  }
  bin_sum_ += r.joint_error->squaredNorm() / nq_;
  if (++bin_count_ == bin_steps_) {
    bin_mse_.push_back(bin_sum_ / bin_count_);
    bin_sum_ = 0.0;
    bin_count_ = 0;
  }
}

void AdaptationRecorder::Finish(const EpisodeEnd& /*end*/, CellOutcome* outcome) {
  const int window_bins = std::max(1, static_cast<int>(std::lround(window_ / kBin)));
  const std::vector<double> rms = WindowedRms(bin_mse_, window_bins);
  json seg_json = json::array();
  for (std::size_t s = 0; s < segments_.size(); ++s) {
    const long b0 = segments_[s].first_bin;
    const long b1 =
        s + 1 < segments_.size() ? segments_[s + 1].first_bin : static_cast<long>(rms.size());
    const double end =
        s + 1 < segments_.size() ? segments_[s + 1].start : segments_[s].start + (b1 - b0) * kBin;
    json j = {{"start", segments_[s].start}, {"end", end}, {"context", segments_[s].context},
              {"payload", segments_[s].name}};
    if (s > 0 && b1 > b0) {
      const std::vector<double> e(rms.begin() + b0, rms.begin() + b1);
      const AdaptationResult a = AdaptationTime(e, kBin, window_, factor_, delta_);
      j["adaptation_time"] = a.time;
      j["censored"] = a.censored;
      j["settled_error"] = a.e_inf;
    } else {
      j["adaptation_time"] = nullptr;
      j["censored"] = nullptr;
    }
    seg_json.push_back(j);
  }
  outcome->metrics["segments"] = seg_json;
}

// ---------------------------------------------------------------------------------------------
// ContextRecorder

ContextRecorder::ContextRecorder(const LoadSchedule& schedule, const Method& method,
                                 std::vector<int> separation_truth, long total_steps)
    : discrete_(schedule.num_contexts() > 0), method_(method) {
  if (discrete_) {
    contexts_.truth.reserve(static_cast<std::size_t>(total_steps));
    contexts_.online.reserve(static_cast<std::size_t>(total_steps));
  }
  for (int c = 0; c < schedule.num_contexts(); ++c) {
    contexts_.names.push_back(schedule.context_name(c));
  }
  contexts_.separation_truth = std::move(separation_truth);
}

void ContextRecorder::OnStep(const StepRecord& r) {
  if (!discrete_ || !r.step->has_sample) return;
  contexts_.truth.push_back(r.sample_context);
  contexts_.online.push_back(r.method->EstimatedContext());
}

void ContextRecorder::Finish(const EpisodeEnd& end, CellOutcome* outcome) {
  for (const OfflineContextEstimate& o : end.offline) {
    contexts_.offline.emplace_back(o.name, o.context);
  }
  contexts_.separation = method_.SeparationHistory();
  json summary = json::object();
  const json context_json = ContextMetrics(contexts_, &summary);
  outcome->metrics["context"] = context_json["context"];
  outcome->metrics["separation"] = context_json["separation"];
  for (auto& [key, value] : summary.items()) outcome->metrics["summary"][key] = value;
}

// ---------------------------------------------------------------------------------------------
// SnapshotRecorder

SnapshotRecorder::SnapshotRecorder(const SnapshotSettings& settings, const sim::ArmModel& arm,
                                   const Trajectory& trajectory, double dt,
                                   long learning_end_step)
    : settings_(settings),
      arm_(arm),
      dyn_(arm),
      dt_(dt),
      period_steps_(trajectory.period_steps()),
      trail_every_(std::max<long>(1, trajectory.period_steps() / 240)),
      learning_end_step_(learning_end_step) {
  Eigen::VectorXd q(arm.nq), qd(arm.nq), qdd(arm.nq);
  for (long k = 0; k <= period_steps_; k += trail_every_) {
    trajectory.At(k % period_steps_, q, qd, qdd);
    desired_path_.push_back(sim::EndEffectorPose(arm_, &dyn_, q).translation());
  }
}

void SnapshotRecorder::Take(const char* label, long k, int iteration, const VectorUpTo7d& q,
                            const std::vector<sim::Payload>& payloads) {
  if (!settings_.Takes(label) || !q.allFinite()) return;
  SnapshotFrame f;
  f.label = label;
  f.t = k * dt_;
  f.iteration = iteration;
  f.q = q;
  f.payloads = payloads;
  f.desired_path = desired_path_;
  for (std::size_t i = 0; i < actual_steps_.size(); ++i) {
    if (actual_steps_[i] >= k - period_steps_) f.actual_path.push_back(actual_path_[i]);
  }
  frames_.push_back(std::move(f));
}

void SnapshotRecorder::OnStep(const StepRecord& r) {
  const long k = r.step->k;
  const VectorUpTo7d& q = *r.step->q;
  schedule_ = r.schedule;
  if (k % trail_every_ == 0) {
    actual_path_.push_back(sim::EndEffectorPose(arm_, &dyn_, q).translation());
    actual_steps_.push_back(k);
  }
  if (k == 0) Take("start", k, r.step->iteration, q, r.schedule->payloads());
  if (k > 0 && k == learning_end_step_) {
    Take("end_of_learning", k, r.step->iteration, q, r.schedule->payloads());
  }
  if (r.load_switched && switch_shots_ < settings_.max_switches) {
    Take("switch", k, r.step->iteration, q, r.schedule->payloads());
    ++switch_shots_;
  }
}

void SnapshotRecorder::Finish(const EpisodeEnd& end, CellOutcome* /*outcome*/) {
  if (end.steps_run <= 0 || schedule_ == nullptr) return;
  if (end.q->allFinite()) {
    actual_path_.push_back(sim::EndEffectorPose(arm_, &dyn_, *end.q).translation());
    actual_steps_.push_back(end.steps_run);
  }
  Take("end", end.steps_run, static_cast<int>((end.steps_run - 1) / period_steps_), *end.q,
       schedule_->payloads());
}

}  // namespace adb::harness
