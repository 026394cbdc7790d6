#include "results/metric_registry.h"

#include <array>

namespace adb::results {
namespace {

using D = Direction;
using S = Scope;
using G = GroupReduction;
using Dm = Domain;

// clang-format off
constexpr std::array kMetrics = {
    MetricInfo{"nmse", false, "nMSE", "", D::kLowerBetter, S::kPerJointPerIteration,
               "the last iteration's value, averaged over joints", G::kMeanStudentT, true,
               "Per joint, mean squared error of the predicted torque over the variance of the "
               "true torque on held-out samples (every second sample).", Dm::kPositive},
    MetricInfo{"feedback_ratio", false, "feedback ratio", "", D::kLowerBetter,
               S::kPerJointPerIteration, "the last iteration's value, averaged over joints",
               G::kMeanStudentT, false,
               "Per joint, sum|tau_fb| / sum(|tau_ff| + |tau_fb|) over an iteration.",
               Dm::kUnitInterval},
    MetricInfo{"tracking_error", false, "tracking error", "rad\u00b2", D::kLowerBetter,
               S::kPerJointPerIteration, "the last iteration's value, averaged over joints",
               G::kMeanStudentT, true, "Per joint mean squared joint-angle error [rad^2].",
               Dm::kPositive},
    MetricInfo{"task_space_error", false, "task-space error", "m", D::kLowerBetter,
               S::kPerIteration, "the last iteration's value", G::kMeanStudentT, true,
               "Mean task-space end-effector error [m] (7-DOF arm).", Dm::kPositive},
    MetricInfo{"adaptation_time", false, "adaptation time", "s", D::kLowerBetter, S::kPerSwitch,
               "the mean over the recovered (uncensored) switches", G::kOverSwitches, false,
               "Time after a load switch until the windowed RMS tracking error is back within "
               "1.2 e_before + 0.001 rad of the method's own settled error before the switch "
               "(median over the previous segment's last quarter) and stays there to the end of "
               "the segment [s]; censored (> T, T the observed length) when it never returns; "
               "none for a switch without a settled before. Over seeds: the mean over the "
               "recovered (seed, switch) pairs, beside adaptation_recovered.",
               Dm::kNonNegative},
    MetricInfo{"adaptation_recovered", false, "recovered switches", "", D::kHigherBetter,
               S::kPerSwitch, "the share of the switches with a settled before that recovered",
               G::kOverSwitches, false,
               "Share k / n of the (seed, switch) pairs with a settled before whose error "
               "returned within the band of its level before the switch (n: the summary's n).", Dm::kUnitInterval},
    MetricInfo{"adaptation_censored", false, "censored adaptations", "", D::kLowerBetter,
               S::kPerSwitch, "the number of censored switches", G::kMeanStudentT, false,
               "Number of switches after which the tracking error never returned within the band "
               "of its level before the switch (adaptation time censored).", Dm::kNonNegative},
    MetricInfo{"adaptation_censored_at", false, "censored after", "s", D::kNone, S::kPerSwitch,
               "the shortest observed length after a censored switch", G::kOverSwitches, false,
               "T of the censored switches' \"> T s\": the shortest time observed after a switch "
               "whose error never returned [s] (over seeds: the shortest over the pairs).", Dm::kNonNegative},
    MetricInfo{"settling_time", false, "settling time", "s", D::kLowerBetter, S::kPerSwitch,
               "the mean over the uncensored switches", G::kMeanStudentT, false,
               "Time after a load switch until the windowed RMS tracking error stays below "
               "1.2 e_inf + 0.001 rad, e_inf the median over the segment's own last quarter [s]: "
               "settling to whatever level the segment ends at; censored when it never does.", Dm::kNonNegative},
    MetricInfo{"settling_censored", false, "censored settlings", "", D::kLowerBetter,
               S::kPerSwitch, "the number of censored switches", G::kMeanStudentT, false,
               "Number of switches after which the tracking error never settled to the segment's "
               "own final level (settling time censored).", Dm::kNonNegative},
    MetricInfo{"switch_error_ratio", false, "switch error ratio", "", D::kLowerBetter,
               S::kPerSwitch, "the geometric mean over the switches", G::kOverSwitches, true,
               "Settled windowed RMS tracking error after a load switch (the segment's own last "
               "quarter) over the settled error before it (the previous segment's): > 1 worse "
               "after the change. Over seeds: the geometric mean over the (seed, switch) pairs.", Dm::kPositive},
    MetricInfo{"context_accuracy", false, "context accuracy", "", D::kHigherBetter, S::kPerCell,
               "over the test episode's observed samples", G::kMeanStudentT, false,
               "Share of the test episode's observed samples whose online context estimate (after "
               "the sample) is the true context the sample was measured under; discrete load "
               "schedules and methods that estimate a context, else null.", Dm::kUnitInterval},
    MetricInfo{"context_accuracy_smoothed", false, "context accuracy (smoothed)", "",
               D::kHigherBetter, S::kPerCell, "over the test episode's observed samples",
               G::kMeanStudentT, false,
               "As context_accuracy, for the forward-backward smoothed estimate over the recorded "
               "episode.", Dm::kUnitInterval},
    MetricInfo{"context_accuracy_viterbi", false, "context accuracy (Viterbi)", "",
               D::kHigherBetter, S::kPerCell, "over the test episode's observed samples",
               G::kMeanStudentT, false,
               "As context_accuracy, for the Viterbi alignment over the recorded episode.",
               Dm::kUnitInterval},
    MetricInfo{"context_accuracy_", true, "context accuracy", "", D::kHigherBetter, S::kPerCell,
               "over the test episode's observed samples", G::kMeanStudentT, false,
               "As context_accuracy, for the named offline estimate over the recorded episode.",
               Dm::kUnitInterval},
    MetricInfo{"separation_accuracy", false, "separation accuracy", "", D::kHigherBetter,
               S::kPerIteration, "the last separation iteration's value", G::kMeanStudentT, false,
               "Share of the unlabeled training samples assigned to the right context after the "
               "last separation (EM) iteration, labels matched to the true contexts by the best "
               "permutation; null for methods that do not separate.", Dm::kUnitInterval},
    MetricInfo{"mass_nmse", false, "mass nMSE", "", D::kLowerBetter, S::kPerCell,
               "over the test episode", G::kMeanStudentT, true,
               "Mean squared error of the payload-mass estimate over the test episode over the "
               "variance of the true mass.", Dm::kPositive},
    MetricInfo{"mass_nmse_", true, "mass nMSE", "", D::kLowerBetter, S::kPerCell,
               "over the test episode", G::kMeanStudentT, true,
               "As mass_nmse, for the named offline estimate (e.g. smoothed) over the recorded "
               "episode.", Dm::kPositive},
    MetricInfo{"load_param_nmse.", true, "load parameter nMSE", "", D::kLowerBetter,
               S::kPerParameter,
               "the time-averaged squared error after the settling window over the true value's "
               "variance (for a non-stationary schedule the nMSE over the episode's time series)",
               G::kRatioOverTrials, true,
               "nMSE of one estimated inertial parameter of a link with its load: over the trials "
               "(seeds), sum err^2 / sum (pi - mean pi)^2.", Dm::kPositive},
    MetricInfo{"estimate_settling_time", false, "estimate settling time", "s", D::kLowerBetter,
               S::kPerSwitch, "the mean over the switches", G::kMeanStudentT, false,
               "Time after a load switch until a continuous estimate stays within its tolerance "
               "of the truth [s].", Dm::kNonNegative},
    MetricInfo{"physically_consistent", false, "physically consistent", "", D::kHigherBetter,
               S::kPerCell, "over the test episode's steps", G::kMeanStudentT, false,
               "Share of the test episode's steps whose estimate of a link's inertial parameters "
               "(with its load; those not estimated at the values the method assumes) is a "
               "physically consistent body: positive mass and a positive-definite pseudo-inertia "
               "(the inertia about the centre of mass positive definite, satisfying the triangle "
               "inequalities); methods that estimate a body, else null.", Dm::kUnitInterval},
};
// clang-format on

}  // namespace

const char* ToString(Direction d) {
  switch (d) {
    case Direction::kLowerBetter:
      return "lower";
    case Direction::kHigherBetter:
      return "higher";
    case Direction::kNone:
      return "none";
  }
  return "none";
}

const char* ToString(Domain d) {
  switch (d) {
    case Domain::kUnstated:
      return "unstated";
    case Domain::kReal:
      return "real";
    case Domain::kNonNegative:
      return "non-negative";
    case Domain::kPositive:
      return "positive";
    case Domain::kUnitInterval:
      return "unit interval";
  }
  return "unstated";
}

std::span<const MetricInfo> Metrics() { return kMetrics; }

const MetricInfo* FindMetric(std::string_view name) {
  for (const MetricInfo& m : kMetrics) {
    if (!m.family && m.name == name) return &m;
  }
  for (const MetricInfo& m : kMetrics) {
    if (m.family && name.size() > m.name.size() && name.substr(0, m.name.size()) == m.name) {
      return &m;
    }
  }
  return nullptr;
}

Direction MetricDirection(std::string_view name) {
  const MetricInfo* m = FindMetric(name);
  return m != nullptr ? m->direction : Direction::kNone;
}

std::string MetricTitle(std::string_view name) {
  const MetricInfo* m = FindMetric(name);
  if (m == nullptr) return std::string(name);
  if (!m->family) return std::string(m->title);
  return std::string(m->title) + " (" + std::string(name.substr(m->name.size())) + ")";
}

std::string MetricAxisTitle(std::string_view name) {
  const MetricInfo* m = FindMetric(name);
  const std::string title = MetricTitle(name);
  if (m == nullptr || m->unit.empty()) return title;
  return title + " [" + std::string(m->unit) + "]";
}

bool MetricLogScale(std::string_view name) {
  const MetricInfo* m = FindMetric(name);
  return m != nullptr && m->log_scale;
}

Domain MetricDomain(std::string_view name) {
  const MetricInfo* m = FindMetric(name);
  return m != nullptr ? m->domain : Domain::kReal;
}

std::size_t MetricRank(std::string_view name) {
  const MetricInfo* m = FindMetric(name);
  return m != nullptr ? static_cast<std::size_t>(m - kMetrics.data()) : kMetrics.size();
}

}  // namespace adb::results
