#include "harness/recorders.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>

#include "estimate/inertia_param.h"
#include "harness/estimate_metrics.h"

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
  if (!est.posterior.empty()) posterior_.push_back(est.posterior);
  step_.push_back(std::lround(s.t / dt_));
}

void SeriesRecorder::Finish(const EpisodeEnd& end, CellOutcome* outcome) {
  json s = {{"t", t_},
            {"q", q_},
            {"q_des", q_des_},
            {"tau_ff", ff_},
            {"tau_fb", fb_},
            {"tracking_error_rms", err_},
            {"payload_mass", mass_},
            {"context", context_}};
  if (task_) s["task_space_error"] = task_err_;
  bool any_est = false;
  for (const int c : est_context_) any_est |= c >= 0;
  if (any_est) s["estimated_context"] = est_context_;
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

AdaptationRecorder::AdaptationRecorder(const EpisodeSettings& settings, int nq, long period_steps,
                                       long total_steps)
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
    segments_.push_back(
        Segment{r.step->t, schedule.context(),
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
  std::optional<double> previous_level;  // the settled error of the segment before
  for (std::size_t s = 0; s < segments_.size(); ++s) {
    const long b0 = segments_[s].first_bin;
    const long b1 =
        s + 1 < segments_.size() ? segments_[s + 1].first_bin : static_cast<long>(rms.size());
    const double end =
        s + 1 < segments_.size() ? segments_[s + 1].start : segments_[s].start + (b1 - b0) * kBin;
    json j = {{"start", segments_[s].start},
              {"end", end},
              {"context", segments_[s].context},
              {"payload", segments_[s].name}};
    const std::vector<double> e(rms.begin() + b0, rms.begin() + std::max(b0, b1));
    // this segment's own settled level, and the one before the switch
    const std::optional<double> level = SettledLevel(e, kBin, window_);
    std::optional<double> before;
    if (s == 0) {
      j["before"] = nullptr;
      j["before_reason"] = "first segment";
    } else if (!previous_level) {
      j["before"] = nullptr;
      j["before_reason"] = "previous segment shorter than four windows";
    } else {
      before = previous_level;
      j["before"] = {{"settled_error", *before}, {"context", segments_[s - 1].context}};
    }
    j["settled_error"] = level ? json(*level) : json(nullptr);
    if (s > 0 && !e.empty()) {
      // today's settling rule, to the segment's own final level
      const SettlingResult st = ErrorSettlingTime(e, kBin, window_, factor_, delta_);
      j["settling_time"] = st.time;
      j["settling_censored"] = st.censored;
    } else {
      j["settling_time"] = nullptr;
      j["settling_censored"] = nullptr;
    }
    // recovery to the band of the level before the switch
    j["adaptation_time"] = nullptr;
    j["censored"] = nullptr;
    if (before && static_cast<double>(e.size()) * kBin < window_) {
      j["adaptation_reason"] = "segment shorter than one window after the switch";
    } else if (before) {
      const AdaptationResult a = AdaptationTime(e, kBin, *before, factor_, delta_);
      j["adaptation_time"] = a.time;
      j["censored"] = a.censored;
      j["adaptation_band"] = a.threshold;
    }
    j["switch_error_ratio"] =
        before && level && *before > 0.0 ? json(*level / *before) : json(nullptr);
    previous_level = level;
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
                                   const Trajectory& trajectory, double dt, long learning_end_step)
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

// ---------------------------------------------------------------------------------------------
// EstimateRecorder

namespace {

const char* KindName(EstimateKind kind) {
  switch (kind) {
    case EstimateKind::kMass:
      return "mass";
    case EstimateKind::kLoadParam:
      return "load_param";
    case EstimateKind::kVector:
      return "vector";
  }
  return "vector";
}

// a finite number, or null
json NumberOrNull(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
json NumberOrNull(const std::optional<double>& v) { return v ? NumberOrNull(*v) : json(nullptr); }

}  // namespace

EstimateRecorder::EstimateRecorder(const sim::ArmModel& arm, const Method& method, long total_steps,
                                   double settle_time)
    : truth_(arm, method.EstimatedQuantities()), settle_time_(settle_time), m_(truth_.size()) {
  for (const EstimatedQuantity& q : truth_.quantities()) {
    for (int j = 0; j < q.size; ++j) {
      names_.push_back(q.size == 1 ? q.name : q.name + "[" + std::to_string(j) + "]");
    }
  }
  values_.setZero(m_);
  truth_now_.setConstant(m_, std::numeric_limits<double>::quiet_NaN());
  if (m_ == 0) return;
  body_.setZero(kNumInertialParams);
  has_body_ = method.ReadLoadBody(body_);
  const auto n = static_cast<std::size_t>(std::max<long>(0, total_steps));
  t_.reserve(n);
  est_.reserve(n * m_);
  tru_.reserve(n * m_);
  series_est_.assign(m_, {});
  series_tru_.assign(m_, {});
}

void EstimateRecorder::OnStep(const StepRecord& r) {
  if (m_ == 0) return;
  // the truth changes only with the payloads
  if (r.load_changed || t_.empty()) truth_.Compute(r.schedule->payloads(), truth_now_);
  r.method->ReadEstimates(values_);
  t_.push_back(r.step->t);
  // whether the body the estimate implies is a physical one
  if (has_body_ && r.method->ReadLoadBody(body_)) {
    ++body_steps_;
    if (estimate::IsPhysicallyConsistent(body_)) ++consistent_steps_;
  }
  for (int i = 0; i < m_; ++i) {
    est_.push_back(values_[i]);
    tru_.push_back(truth_now_[i]);
  }
  if (!r.series_point) return;
  series_t_.push_back(r.step->t);
  for (int i = 0; i < m_; ++i) {
    series_est_[i].push_back(values_[i]);
    series_tru_[i].push_back(truth_now_[i]);
  }
}

void EstimateRecorder::Finish(const EpisodeEnd& end, CellOutcome* outcome) {
  if (m_ == 0) return;
  const std::size_t n = t_.size();
  // one flattened value's full-rate column
  auto column = [&](const std::vector<double>& v, int i) {
    std::vector<double> c(n);
    for (std::size_t k = 0; k < n; ++k) c[k] = v[k * m_ + i];
    return c;
  };
  json& summary = outcome->metrics["summary"];
  json components = json::object();
  json quantities = json::array();
  std::vector<double> settling;
  int value = 0;
  for (const EstimatedQuantity& q : truth_.quantities()) {
    json jq = {{"name", q.name}, {"unit", q.unit}, {"kind", KindName(q.kind)}, {"size", q.size}};
    if (q.kind == EstimateKind::kLoadParam) {
      jq["link"] = q.link;
      jq["param"] = kInertialParamNames[q.param];
    }
    if (q.kind != EstimateKind::kVector) {
      const std::vector<double> est = column(est_, value);
      const std::vector<double> tru = column(tru_, value);
      // the estimate over the whole test episode
      const std::optional<double> nmse = EstimateNmse(est, tru);
      jq["nmse"] = NumberOrNull(nmse);
      // settling after each switch of the truth
      json jsettle = json::array();
      for (const SettlingTime& st :
           EstimateSettlingTimes(t_, est, tru, SettlingBand{0.0, kSettlingRelative})) {
        jsettle.push_back(
            {{"switch_time", st.switch_time}, {"time", st.time}, {"censored", st.censored}});
        if (!st.censored) settling.push_back(st.time);
      }
      jq["settling"] = jsettle;
      if (q.kind == EstimateKind::kMass) {
        summary["mass_nmse"] = NumberOrNull(nmse);
        for (const OfflineEstimate& o : end.offline_estimates) {
          // offline row k estimates the sample completed at step k + 1
          if (o.values.cols() != m_ || o.values.rows() + 1 != static_cast<Eigen::Index>(n)) {
            continue;
          }
          std::vector<double> oe(n - 1), ot(n - 1);
          for (std::size_t k = 0; k + 1 < n; ++k) {
            oe[k] = o.values(static_cast<Eigen::Index>(k), value);
            ot[k] = tru[k + 1];
          }
          summary["mass_nmse_" + o.name] = NumberOrNull(EstimateNmse(oe, ot));
        }
      } else {
        // a load parameter: scored after the settling window
        const LoadParamScore score = ScoreLoadParam(t_, est, tru, settle_time_);
        const std::string metric = std::string("load_param_nmse.") + kInertialParamNames[q.param];
        jq["squared_error"] = NumberOrNull(score.squared_error);
        jq["truth"] = NumberOrNull(score.truth);
        jq["truth_variance"] = NumberOrNull(score.truth_variance);
        jq["samples"] = score.samples;
        if (score.nmse) {
          // a truth that varies within the cell: its own nMSE over the time series
          summary[metric] = NumberOrNull(score.nmse);
        } else if (score.samples > 0) {
          // stationary: the cell's share of the across-trials nMSE
          summary[metric] = NumberOrNull(score.squared_error);
          components[metric] = {{"sq_error", NumberOrNull(score.squared_error)},
                                {"truth", NumberOrNull(score.truth)}};
        }
      }
    }
    value += q.size;
    quantities.push_back(std::move(jq));
  }
  double settle_sum = 0.0;
  for (const double s : settling) settle_sum += s;
  summary["estimate_settling_time"] =
      settling.empty() ? json(nullptr) : json(settle_sum / static_cast<double>(settling.size()));
  if (has_body_) {
    summary["physically_consistent"] =
        body_steps_ > 0
            ? json(static_cast<double>(consistent_steps_) / static_cast<double>(body_steps_))
            : json(nullptr);
  }
  json est = {{"quantities", quantities}};
  for (auto& [key, v] : components.items()) est[key] = std::move(v);
  outcome->metrics["estimates"] = std::move(est);
  // the series
  json series = json::object();
  for (int i = 0; i < m_; ++i) {
    json e = {{"unit", ""}, {"estimate", series_est_[i]}};
    const bool has_truth = truth_.has_truth(i);
    if (has_truth) {
      json tv = json::array();
      for (const double v : series_tru_[i]) tv.push_back(NumberOrNull(v));
      e["truth"] = std::move(tv);
    } else {
      e["truth"] = nullptr;
    }
    series[names_[i]] = std::move(e);
  }
  int i = 0;
  for (const EstimatedQuantity& q : truth_.quantities()) {
    for (int j = 0; j < q.size; ++j) series[names_[i++]]["unit"] = q.unit;
  }
  outcome->series["estimates"] = std::move(series);
}

}  // namespace adb::harness
