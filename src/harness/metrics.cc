#include "harness/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/check.h"
#include "estimate/labels.h"

namespace adb::harness {

using nlohmann::json;

IterationAccumulator::IterationAccumulator(int nq)
    : nq_(nq), err2_(nq), ff_abs_(nq), fb_abs_(nq), pred_err2_(nq), y_sum_(nq), y_sum2_(nq) {
  Reset();
}

void IterationAccumulator::Reset() {
  steps_ = held_out_ = task_steps_ = 0;
  task_err_sum_ = 0.0;
  err2_.setZero();
  ff_abs_.setZero();
  fb_abs_.setZero();
  pred_err2_.setZero();
  y_sum_.setZero();
  y_sum2_.setZero();
}

void IterationAccumulator::AddStep(const Eigen::Ref<const Eigen::VectorXd>& joint_error,
                                   const Eigen::Ref<const Eigen::VectorXd>& tau_ff,
                                   const Eigen::Ref<const Eigen::VectorXd>& tau_fb,
                                   double task_error) {
  err2_.array() += joint_error.array().square();
  ff_abs_.array() += tau_ff.array().abs();
  fb_abs_.array() += tau_fb.array().abs();
  if (task_error >= 0.0) {
    task_err_sum_ += task_error;
    ++task_steps_;
  }
  ++steps_;
}

void IterationAccumulator::AddHeldOut(const Eigen::Ref<const Eigen::VectorXd>& predicted,
                                      const Eigen::Ref<const Eigen::VectorXd>& truth) {
  pred_err2_.array() += (predicted - truth).array().square();
  y_sum_ += truth;
  y_sum2_.array() += truth.array().square();
  ++held_out_;
}

json IterationAccumulator::Finish(int iteration) const {
  json r;
  r["iteration"] = iteration;
  r["steps"] = steps_;
  r["held_out"] = held_out_;
  json fb = json::array(), te = json::array();
  for (int i = 0; i < nq_; ++i) {
    const double total = ff_abs_[i] + fb_abs_[i];
    fb.push_back(total > 0.0 ? json(fb_abs_[i] / total) : json(nullptr));
    te.push_back(steps_ > 0 ? json(err2_[i] / steps_) : json(nullptr));
  }
  r["feedback_ratio"] = fb;
  r["tracking_error"] = te;
  if (held_out_ > 1) {
    json nmse = json::array();
    for (int i = 0; i < nq_; ++i) {
      const double n = static_cast<double>(held_out_);
      const double mean = y_sum_[i] / n;
      const double var = y_sum2_[i] / n - mean * mean;
      nmse.push_back(var > 1e-12 ? json((pred_err2_[i] / n) / var) : json(nullptr));
    }
    r["nmse"] = nmse;
  } else {
    r["nmse"] = nullptr;
  }
  r["task_space_error"] = task_steps_ > 0 ? json(task_err_sum_ / task_steps_) : json(nullptr);
  return r;
}

std::vector<double> WindowedRms(const std::vector<double>& bin_mse, int window_bins) {
  ADB_THROW_UNLESS(window_bins >= 1);
  std::vector<double> out(bin_mse.size());
  double sum = 0.0;
  for (std::size_t k = 0; k < bin_mse.size(); ++k) {
    sum += bin_mse[k];
    if (k >= static_cast<std::size_t>(window_bins)) sum -= bin_mse[k - window_bins];
    const double n = static_cast<double>(std::min<std::size_t>(k + 1, window_bins));
    out[k] = std::sqrt(std::max(0.0, sum / n));
  }
  return out;
}

namespace {

// the median over the last quarter of a non-empty series
double LastQuarterMedian(const std::vector<double>& e) {
  const std::size_t q = e.size() - std::max<std::size_t>(1, e.size() / 4);
  std::vector<double> tail(e.begin() + static_cast<long>(q), e.end());
  std::nth_element(tail.begin(), tail.begin() + static_cast<long>(tail.size() / 2), tail.end());
  return tail[tail.size() / 2];
}

// the index of the last sample at or above `threshold`; -1 when there is none
long LastAbove(const std::vector<double>& e, double threshold) {
  for (long k = static_cast<long>(e.size()) - 1; k >= 0; --k) {
    if (e[k] > threshold) return k;
  }
  return -1;
}

}  // namespace

std::optional<double> SettledLevel(const std::vector<double>& e, double step, double window) {
  if (e.empty() || static_cast<double>(e.size()) * step < 4.0 * window) return std::nullopt;
  return LastQuarterMedian(e);
}

SettlingResult ErrorSettlingTime(const std::vector<double>& e, double step, double window,
                                 double factor, double delta) {
  SettlingResult r;
  const double length = e.size() * step;
  r.time = length;
  const std::optional<double> level = SettledLevel(e, step, window);
  if (!level) return r;
  r.e_inf = *level;
  const double threshold = factor * r.e_inf + delta;
  // the first time after which the error stays below the threshold
  long last_above = -1;
  for (long k = static_cast<long>(e.size()) - 1; k >= 0; --k) {
    if (e[k] >= threshold) {
      last_above = k;
      break;
    }
  }
  if (last_above == static_cast<long>(e.size()) - 1) return r;  // never settles
  r.time = (last_above + 1) * step;
  r.censored = false;
  return r;
}

AdaptationResult AdaptationTime(const std::vector<double>& e, double step, double e_before,
                                double factor, double delta) {
  ADB_THROW_UNLESS(!e.empty());
  AdaptationResult r;
  r.threshold = factor * e_before + delta;
  r.time = static_cast<double>(e.size()) * step;
  const long last_above = LastAbove(e, r.threshold);
  if (last_above == static_cast<long>(e.size()) - 1) return r;  // not back in the band
  r.time = static_cast<double>(last_above + 1) * step;
  r.censored = false;
  return r;
}

namespace {

std::optional<double> MeanOf(const json& arr) {
  if (!arr.is_array()) return std::nullopt;
  double s = 0.0;
  int n = 0;
  for (const json& v : arr) {
    if (v.is_number()) {
      s += v.get<double>();
      ++n;
    }
  }
  if (n == 0) return std::nullopt;
  return s / n;
}

}  // namespace

json SummaryScalars(const json& per_iteration, const json& segments) {
  json s = {{"nmse", nullptr},
            {"feedback_ratio", nullptr},
            {"tracking_error", nullptr},
            {"task_space_error", nullptr},
            {"adaptation_time", nullptr},
            {"adaptation_recovered", nullptr},
            {"settling_time", nullptr},
            {"switch_error_ratio", nullptr}};
  if (per_iteration.is_array() && !per_iteration.empty()) {
    const json& last = per_iteration.back();
    for (const char* key : {"nmse", "feedback_ratio", "tracking_error"}) {
      if (const auto m = MeanOf(last[key])) s[key] = *m;
    }
    if (last["task_space_error"].is_number()) s["task_space_error"] = last["task_space_error"];
  }
  double adapt_sum = 0.0, settle_sum = 0.0, log_ratio_sum = 0.0;
  double censored_at = std::numeric_limits<double>::infinity();
  int recovered = 0, censored = 0, settled = 0, settle_censored = 0, ratios = 0;
  const auto number = [](const json& seg, const char* key) -> std::optional<double> {
    if (!seg.contains(key) || !seg[key].is_number()) return std::nullopt;
    return seg[key].get<double>();
  };
  if (segments.is_array()) {
    for (const json& seg : segments) {
      if (const auto t = number(seg, "adaptation_time")) {
        if (seg.value("censored", false)) {
          ++censored;
          censored_at = std::min(censored_at, *t);
        } else {
          adapt_sum += *t;
          ++recovered;
        }
      }
      if (const auto t = number(seg, "settling_time")) {
        if (seg.value("settling_censored", false)) {
          ++settle_censored;
        } else {
          settle_sum += *t;
          ++settled;
        }
      }
      if (const auto r = number(seg, "switch_error_ratio"); r && *r > 0.0) {
        log_ratio_sum += std::log(*r);
        ++ratios;
      }
    }
  }
  if (recovered > 0) s["adaptation_time"] = adapt_sum / recovered;
  if (recovered + censored > 0) {
    s["adaptation_recovered"] = static_cast<double>(recovered) / (recovered + censored);
  }
  s["adaptation_censored"] = censored;
  s["adaptation_censored_at"] = censored > 0 ? json(censored_at) : json(nullptr);
  if (settled > 0) s["settling_time"] = settle_sum / settled;
  s["settling_censored"] = settle_censored;
  if (ratios > 0) s["switch_error_ratio"] = std::exp(log_ratio_sum / ratios);
  return s;
}

namespace {

json ToJson(const Eigen::MatrixXi& m) {
  json rows = json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    json r = json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) r.push_back(m(i, j));
    rows.push_back(r);
  }
  return rows;
}

int MaxLabel(const std::vector<int>& v) {
  int m = -1;
  for (const int x : v) m = std::max(m, x);
  return m;
}

}  // namespace

json ContextMetrics(const ContextRecord& r, json* summary) {
  const int k = static_cast<int>(r.names.size());
  (*summary)["context_accuracy"] = nullptr;
  (*summary)["context_accuracy_smoothed"] = nullptr;
  (*summary)["context_accuracy_viterbi"] = nullptr;
  (*summary)["separation_accuracy"] = nullptr;
  json out = {{"context", nullptr}, {"separation", nullptr}};
  // separation per iteration, each matched by its own best permutation
  std::vector<int> matching;
  if (!r.separation.empty() && !r.separation_truth.empty()) {
    json acc = json::array();
    Eigen::MatrixXi confusion;
    for (const std::vector<int>& labels : r.separation) {
      ADB_CHECK_SIZE(labels.size(), r.separation_truth.size());
      const int ke = std::max(k, MaxLabel(labels) + 1);
      const Eigen::MatrixXi c = estimate::ConfusionMatrix(r.separation_truth, labels, k, ke);
      matching = estimate::BestMatching(c);
      const std::vector<int> mapped = estimate::Relabel(labels, matching);
      confusion = estimate::ConfusionMatrix(r.separation_truth, mapped, k, k);
      acc.push_back(estimate::Accuracy(confusion));
    }
    (*summary)["separation_accuracy"] = acc.back();
    out["separation"] = {{"accuracy", acc},
                         {"confusion", ToJson(confusion)},
                         {"matching", matching},
                         {"samples", r.separation_truth.size()}};
  }
  // online and offline context estimates, through the separation's matching if any
  bool any = false;
  for (const int c : r.online) any |= c >= 0;
  if (k == 0 || r.truth.empty() || !any) return out;
  auto mapped = [&](const std::vector<int>& est) {
    return matching.empty() ? est : estimate::Relabel(est, matching);
  };
  const Eigen::MatrixXi c = estimate::ConfusionMatrix(r.truth, mapped(r.online), k, k);
  json ctx = {{"names", r.names},
              {"matching", matching.empty() ? json(nullptr) : json(matching)},
              {"samples", r.truth.size()},
              {"accuracy", estimate::Accuracy(c)},
              {"confusion", ToJson(c)}};
  (*summary)["context_accuracy"] = ctx["accuracy"];
  for (const auto& [name, est] : r.offline) {
    if (est.size() != r.truth.size()) continue;
    const Eigen::MatrixXi co = estimate::ConfusionMatrix(r.truth, mapped(est), k, k);
    ctx[name] = {{"accuracy", estimate::Accuracy(co)}, {"confusion", ToJson(co)}};
    (*summary)["context_accuracy_" + name] = ctx[name]["accuracy"];
  }
  out["context"] = ctx;
  return out;
}

}  // namespace adb::harness
