#include "stats/gate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace adb::stats {
namespace {

using nlohmann::json;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kRoundingSpread = 1e-9;     // relative spread of the d_i taken as zero
constexpr double kBoundaryTolerance = 1e-9;  // relative distance to min_effect taken as equal

// the number of distinct values
int Distinct(std::span<const double> v) {
  std::vector<double> s(v.begin(), v.end());
  std::sort(s.begin(), s.end());
  return static_cast<int>(std::unique(s.begin(), s.end()) - s.begin());
}

std::string Num(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4g", x);
  return buf;
}

void CheckFinite(std::span<const double> v, const char* who) {
  for (const double x : v) {
    if (!std::isfinite(x)) throw std::invalid_argument(std::string(who) + ": non-finite value");
  }
}

constexpr const char* kOneDistinct = "deterministic (1 distinct seed)";

// (new - base) / |base|, +-inf for a zero base, 0 when both are 0
double Relative(double next, double base) {
  const double diff = next - base;
  if (base != 0.0) return diff / std::abs(base);
  return diff == 0.0 ? 0.0 : std::copysign(std::numeric_limits<double>::infinity(), diff);
}

// a change beyond min effect becomes regressed, improved or changed by the direction
Verdict ChangeVerdict(double rel, Direction direction) {
  if (direction == Direction::kUnknown) return Verdict::kChanged;
  const bool worse = (direction == Direction::kLowerBetter) == (rel > 0);
  return worse ? Verdict::kRegressed : Verdict::kImproved;
}

// a short text for a config value in a difference
std::string Shown(const json& v) {
  if (v.is_null()) return "null";
  const std::string s = v.dump();
  return s.size() > 40 ? "(differs)" : s;
}

void Diff(const json& a, const json& b, const std::string& path, std::vector<std::string>* out) {
  if (a == b) return;
  if (a.is_object() && b.is_object()) {
    for (const auto& [k, v] : a.items()) {
      const std::string p = path.empty() ? k : path + "." + k;
      if (!b.contains(k)) {
        out->push_back(p + ": " + Shown(v) + " -> missing");
      } else {
        Diff(v, b.at(k), p, out);
      }
    }
    for (const auto& [k, v] : b.items()) {
      if (!a.contains(k))
        out->push_back((path.empty() ? k : path + "." + k) + ": missing -> " + Shown(v));
    }
    return;
  }
  const std::string sa = Shown(a), sb = Shown(b);
  out->push_back(path +
                 (sa == "(differs)" || sb == "(differs)" ? ": differs" : ": " + sa + " -> " + sb));
}

}  // namespace

const char* VerdictName(Verdict v) {
  switch (v) {
    case Verdict::kImproved:
      return "improved";
    case Verdict::kRegressed:
      return "regressed";
    case Verdict::kUnchanged:
      return "unchanged";
    case Verdict::kInsufficientData:
      return "insufficient data";
    case Verdict::kChanged:
      return "changed";
    case Verdict::kIdentical:
      return "identical";
    case Verdict::kInconclusive:
      return "inconclusive";
  }
  return "unknown";
}

bool IsChange(Verdict v) {
  return v == Verdict::kImproved || v == Verdict::kRegressed || v == Verdict::kChanged;
}

bool AtLeastMinEffect(double rel_change, double min_effect) {
  if (std::isnan(rel_change) || rel_change == 0.0) return false;
  return std::abs(rel_change) >= min_effect * (1.0 - kBoundaryTolerance);
}

const char* SetVerdictName(SetVerdict v) {
  switch (v) {
    case SetVerdict::kRegression:
      return "regression";
    case SetVerdict::kImprovement:
      return "improvement";
    case SetVerdict::kMixed:
      return "mixed";
    case SetVerdict::kUnchanged:
      return "unchanged";
    case SetVerdict::kIdentical:
      return "identical";
    case SetVerdict::kNotComparable:
      return "not comparable";
  }
  return "unknown";
}

bool SetVerdictFails(SetVerdict v) {
  return v == SetVerdict::kRegression || v == SetVerdict::kMixed;
}

void Tally::Add(Verdict v) {
  switch (v) {
    case Verdict::kImproved:
      ++improved;
      break;
    case Verdict::kRegressed:
      ++regressed;
      break;
    case Verdict::kUnchanged:
      ++unchanged;
      break;
    case Verdict::kInsufficientData:
      ++insufficient;
      break;
    case Verdict::kChanged:
      ++changed;
      break;
    case Verdict::kIdentical:
      ++identical;
      break;
    case Verdict::kInconclusive:
      ++inconclusive;
      break;
  }
}

SetVerdict DecideSet(const Tally& t) {
  if (t.Total() == 0) return SetVerdict::kNotComparable;
  if (t.regressed > 0 && t.improved > 0) return SetVerdict::kMixed;
  if (t.regressed > 0) return SetVerdict::kRegression;
  if (t.improved > 0) return SetVerdict::kImprovement;
  if (t.identical == t.Total()) return SetVerdict::kIdentical;
  return SetVerdict::kUnchanged;
}

PairedTest PairedTTest(std::span<const double> base, std::span<const double> next, double alpha) {
  if (base.size() != next.size()) {
    throw std::invalid_argument("PairedTTest: " + std::to_string(base.size()) + " base vs " +
                                std::to_string(next.size()) + " new values");
  }
  CheckFinite(base, "PairedTTest");
  CheckFinite(next, "PairedTTest");
  PairedTest r;
  r.n = static_cast<int>(base.size());
  if (r.n == 0) return r;
  // log ratios when every value is positive, else differences
  r.log_ratio = std::all_of(base.begin(), base.end(), [](double x) { return x > 0.0; }) &&
                std::all_of(next.begin(), next.end(), [](double x) { return x > 0.0; });
  std::vector<double> d(base.size());
  for (std::size_t i = 0; i < d.size(); ++i) {
    d[i] = r.log_ratio ? std::log(next[i] / base[i]) : next[i] - base[i];
  }
  const SampleStats s = ComputeStats(d);
  r.mean = s.mean;
  r.sd = s.std;
  r.ci_lo = r.ci_hi = r.mean;
  if (r.n < 2) return r;
  // zero variance: every pair changed by the same amount, a consistent change (or none); a
  // spread below 1e-9 of the mean is rounding (x3 computed per seed differs in the last bits)
  const bool all_equal = std::all_of(d.begin(), d.end(), [&](double x) { return x == d[0]; });
  if (all_equal || r.sd <= kRoundingSpread * std::abs(r.mean)) {
    r.sd = 0.0;
    r.t = r.mean == 0.0 ? 0.0 : std::copysign(std::numeric_limits<double>::infinity(), r.mean);
    r.p_value = r.mean == 0.0 ? 1.0 : 0.0;
    return r;
  }
  const double df = r.n - 1.0, se = r.sd / std::sqrt(static_cast<double>(r.n));
  r.t = r.mean / se;
  r.p_value = std::min(1.0, 2.0 * StudentTCdf(-std::abs(r.t), df));
  const double half = StudentTQuantile(1.0 - 0.5 * alpha, df) * se;
  r.ci_lo = r.mean - half;
  r.ci_hi = r.mean + half;
  return r;
}

Decision Decide(std::span<const double> base, std::span<const double> next, bool paired,
                Direction direction, const GateOptions& options) {
  CheckFinite(base, "Decide");
  CheckFinite(next, "Decide");
  if (paired && base.size() != next.size()) {
    throw std::invalid_argument("Decide: paired samples of " + std::to_string(base.size()) +
                                " and " + std::to_string(next.size()) + " values");
  }
  Decision d;
  d.paired = paired;
  d.ratio = d.ratio_lo = d.ratio_hi = kNaN;
  if (base.empty() || next.empty()) {
    d.rel_change = kNaN;
    d.verdict = Verdict::kInsufficientData;
    d.note = base.empty() ? "no base values" : "no new values";
    return d;
  }
  d.mann_whitney = MannWhitneyU(next, base);
  const double base_median = Median(base), new_median = Median(next);
  if (base_median > 0.0 && new_median > 0.0) d.ratio = new_median / base_median;
  d.base_distinct = Distinct(base);
  d.new_distinct = Distinct(next);
  // the seeds of each side are copies of one run: no sample to test
  d.one_distinct =
      base.size() >= 2 && next.size() >= 2 && d.base_distinct == 1 && d.new_distinct == 1;

  // identical values: paired, every pair; unpaired, the same multiset
  bool identical = false;
  if (paired) {
    identical = std::equal(base.begin(), base.end(), next.begin());
  } else {
    std::vector<double> a(base.begin(), base.end()), b(next.begin(), next.end());
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    identical = a == b;
  }
  if (identical) {
    d.test = d.one_distinct ? kOneDistinct : paired ? "paired" : "Mann-Whitney U";
    d.verdict = Verdict::kIdentical;
    d.rel_change = 0.0;
    d.ratio = d.ratio_lo = d.ratio_hi = 1.0;
    d.p_value = d.one_distinct ? kNaN : 1.0;
    d.min_p = d.one_distinct ? kNaN
              : paired
                  ? (base.size() >= 2 ? 0.0 : 1.0)
                  : MinimumPValue(static_cast<int>(next.size()), static_cast<int>(base.size()));
    return d;
  }

  // one distinct seed per side: the deterministic comparison of the two values, by min_effect
  if (d.one_distinct) {
    d.test = kOneDistinct;
    d.rel_change = Relative(next[0], base[0]);
    // the ratio of the two values, without an interval (there is no sample)
    d.ratio = base[0] > 0.0 && next[0] > 0.0 ? next[0] / base[0] : kNaN;
    d.p_value = d.min_p = kNaN;
    d.beyond_min_effect = AtLeastMinEffect(d.rel_change, options.min_effect);
    d.verdict = d.beyond_min_effect ? ChangeVerdict(d.rel_change, direction) : Verdict::kUnchanged;
    if (d.beyond_min_effect) d.note = "a deterministic change, by min-effect alone";
    return d;
  }

  // the effect and the test
  bool reachable = false, consistent = true;
  std::string cannot;  // why the test cannot reach alpha
  if (paired) {
    d.paired_test = PairedTTest(base, next, options.alpha);
    const PairedTest& t = d.paired_test;
    d.test = t.log_ratio ? "paired t (log ratio)" : "paired t (difference)";
    d.p_value = t.p_value;
    if (t.log_ratio) {
      d.ratio = std::exp(t.mean);
      d.ratio_lo = std::exp(t.ci_lo);
      d.ratio_hi = std::exp(t.ci_hi);
      d.rel_change = d.ratio - 1.0;
    } else {
      const double mean_base = ComputeStats(base).mean;
      d.rel_change = Relative(mean_base + t.mean, mean_base);
      if (mean_base != 0.0) {
        d.ratio = 1.0 + t.mean / std::abs(mean_base);
        d.ratio_lo = 1.0 + t.ci_lo / std::abs(mean_base);
        d.ratio_hi = 1.0 + t.ci_hi / std::abs(mean_base);
      }
    }
    reachable = t.n >= 2;
    d.min_p = reachable ? 0.0 : 1.0;
    if (!reachable) cannot = "1 pair: the paired test needs 2 seeds";
  } else {
    d.test = "Mann-Whitney U";
    d.rel_change = Relative(new_median, base_median);
    d.p_value = d.mann_whitney.p_value;
    d.min_p = MinimumPValue(static_cast<int>(next.size()), static_cast<int>(base.size()));
    reachable = d.min_p < options.alpha;
    // the rank effect and the median change must point the same way
    consistent = (d.rel_change > 0) == (d.mann_whitney.effect > 0) && d.mann_whitney.effect != 0.0;
    if (!reachable) {
      cannot = std::to_string(base.size()) + " base vs " + std::to_string(next.size()) +
               " new values: the smallest attainable p is " + Num(d.min_p) + ", not below alpha " +
               Num(options.alpha);
    }
  }

  // the verdict
  d.beyond_min_effect = AtLeastMinEffect(d.rel_change, options.min_effect);
  if (!d.beyond_min_effect) {
    d.verdict = Verdict::kUnchanged;
    return d;
  }
  const bool significant = reachable && d.p_value < options.alpha && consistent;
  if (significant) {
    d.verdict = ChangeVerdict(d.rel_change, direction);
    if (paired && d.paired_test.sd == 0.0) d.note = "the same ratio on every seed";
    return d;
  }
  if (options.fail_on_effect) {
    d.verdict = ChangeVerdict(d.rel_change, direction);
    d.note = "by effect size alone (--fail-on-effect; p " + Num(d.p_value) + ")";
    return d;
  }
  if (!reachable) {
    d.verdict = Verdict::kInsufficientData;
    d.note = cannot;
    return d;
  }
  d.verdict = Verdict::kInconclusive;
  if (!consistent) {
    d.note = "the medians and the ranks disagree on the direction";
  } else if (paired) {
    d.note = "the seeds disagree: p not below alpha, the ratio's interval includes 1";
  } else {
    d.note = "p not below alpha";
  }
  return d;
}

SeedDecision DecideBySeed(const std::map<std::uint64_t, double>& base,
                          const std::map<std::uint64_t, double>& next, bool same_config,
                          Direction direction, const GateOptions& options) {
  SeedDecision out;
  // the seeds both sides have
  if (same_config) {
    for (const auto& [seed, v] : base) {
      const auto it = next.find(seed);
      if (it == next.end()) continue;
      out.seeds.push_back(seed);
      out.base.push_back(v);
      out.next.push_back(it->second);
    }
  }
  const bool paired = !out.seeds.empty();
  if (!paired) {
    out.base.clear();
    out.next.clear();
    for (const auto& [seed, v] : base) out.base.push_back(v);
    for (const auto& [seed, v] : next) out.next.push_back(v);
  }
  out.decision = Decide(out.base, out.next, paired, direction, options);
  return out;
}

std::vector<std::string> ConfigDifferences(const json& base, const json& next) {
  json a = base, b = next;
  if (a.is_object()) a.erase("seed");
  if (b.is_object()) b.erase("seed");
  std::vector<std::string> out;
  Diff(a, b, "", &out);
  return out;
}

}  // namespace adb::stats
