#include "results/summary.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <set>
#include <tuple>
#include <vector>

#include "stats/stats.h"

namespace adb::results {
namespace {

using nlohmann::json;

// the number of distinct values, bitwise
int DistinctCount(std::span<const double> values) {
  std::set<std::uint64_t> bits;
  for (const double v : values) bits.insert(std::bit_cast<std::uint64_t>(v));
  return static_cast<int>(bits.size());
}

// drops the interval of `m` and says why
void NoInterval(GroupMetric* m, const char* note) {
  m->ci95.reset();
  m->ci_method.reset();
  m->ci_of.reset();
  m->ci_note = note;
}

// the value x on the scale an interval of method `method` is computed on, and back
double OnScale(const std::string& method, double x) {
  if (method == "student_t_log") return std::log(x);
  if (method == "student_t_logit") return std::log(x) - std::log1p(-x);
  return x;
}
double FromScale(const std::string& method, double y) {
  if (method == "student_t_log") return std::exp(y);
  if (method == "student_t_logit") return 1.0 / (1.0 + std::exp(-y));
  return y;
}

}  // namespace

GroupMetric MeanOverSeeds(std::span<const double> values, Domain domain) {
  GroupMetric m;
  const stats::SampleStats s = stats::ComputeStats(values);
  m.n_seeds = static_cast<int>(values.size());
  m.n_distinct = DistinctCount(values);
  m.n = m.n_distinct <= 1 ? m.n_distinct : m.n_seeds;
  m.mean = values.empty() ? std::nullopt : std::optional(s.mean);
  m.std = s.std;
  // no interval from identical seeds or too few of them
  if (m.n_distinct <= 1) {
    NoInterval(&m, m.n_seeds > 1 ? "identical seeds" : "n too small");
    return m;
  }
  if (m.n_seeds < kMinSeedsForInterval) {
    NoInterval(&m, "n too small");
    return m;
  }
  const bool positive = std::all_of(values.begin(), values.end(), [](double v) { return v > 0; });
  const bool inside_unit =
      std::all_of(values.begin(), values.end(), [](double v) { return v > 0 && v < 1; });
  // a transformed interval where every value allows it
  if ((domain == Domain::kPositive || domain == Domain::kNonNegative) && positive) {
    m.ci95 = stats::StudentTInterval(values, stats::Scale::kLog);
    m.ci_method = "student_t_log";
    m.ci_of = "geometric_mean";
  } else if (domain == Domain::kUnitInterval && inside_unit) {
    m.ci95 = stats::StudentTInterval(values, stats::Scale::kLogit);
    m.ci_method = "student_t_logit";
    m.ci_of = "logit_mean";
  }
  if (m.ci95 && std::isfinite(m.ci95->first) && std::isfinite(m.ci95->second)) return m;
  // else the Student t interval of the mean, cut to the domain
  if (!std::isfinite(s.ci_lo) || !std::isfinite(s.ci_hi)) {
    NoInterval(&m, "not finite");  // the values' squares overflow
    return m;
  }
  m.ci95 = std::make_pair(s.ci_lo, s.ci_hi);
  m.ci_method = "student_t";
  m.ci_of = "mean";
  const double floor = domain == Domain::kReal || domain == Domain::kUnstated
                           ? -std::numeric_limits<double>::infinity()
                           : 0.0;
  const double ceiling =
      domain == Domain::kUnitInterval ? 1.0 : std::numeric_limits<double>::infinity();
  if (m.ci95->first < floor || m.ci95->second > ceiling) {
    m.ci95 = std::make_pair(std::max(m.ci95->first, floor), std::min(m.ci95->second, ceiling));
    m.ci_method = "student_t_clipped";
  }
  return m;
}

std::vector<std::string> BoundProblems(const GroupMetric& m, std::span<const double> values,
                                       Domain domain) {
  std::vector<std::string> out;
  const auto num = [](double x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", x);
    return std::string(buf);
  };
  // 1. an interval, its method and its note agree; n counts distinct seeds
  if (m.ci95.has_value() != m.ci_method.has_value())
    out.push_back("ci95 and ci_method disagree on whether there is an interval");
  if (!m.ci95 && !m.ci_note) out.push_back("no interval and no ci_note");
  if (m.n_distinct != DistinctCount(values))
    out.push_back("n_distinct " + std::to_string(m.n_distinct) + " but the values have " +
                  std::to_string(DistinctCount(values)) + " distinct");
  if (m.n_distinct == 1 && (m.n != 1 || m.ci95))
    out.push_back("identical seeds with n " + std::to_string(m.n) + " or an interval");
  if (!m.ci95) return out;
  const double lo = m.ci95->first, hi = m.ci95->second;
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo <= hi)) {
    out.push_back("interval [" + num(lo) + ", " + num(hi) + "] is not finite and ordered");
    return out;
  }
  // 2. the domain
  const bool bounded_below = domain == Domain::kPositive || domain == Domain::kNonNegative ||
                             domain == Domain::kUnitInterval;
  if (bounded_below && lo < 0.0) out.push_back("lower bound " + num(lo) + " below 0");
  if (domain == Domain::kUnitInterval && hi > 1.0)
    out.push_back("upper bound " + num(hi) + " above 1");
  const std::string method = m.ci_method.value_or("");
  // 4. a ratio over trials
  if (method == "bootstrap_percentile") {
    const double cap = static_cast<double>(m.n_seeds) / kTruthSpreadTolerance * m.mean.value_or(0);
    if (hi > cap * (1 + 1e-12))
      out.push_back("upper bound " + num(hi) + " beyond n / tolerance x the ratio = " + num(cap));
    return out;
  }
  // 3. within the values widened by their range, on the interval's scale
  if (values.empty()) return out;
  double y_min = std::numeric_limits<double>::infinity(), y_max = -y_min;
  for (const double v : values) {
    y_min = std::min(y_min, OnScale(method, v));
    y_max = std::max(y_max, OnScale(method, v));
  }
  // (compared on the values' scale: a logit bound may round to 0 or 1)
  const double reach = kBoundRangeFactor * (y_max - y_min);
  const double slack = 1e-9 * (1.0 + std::abs(y_min) + std::abs(y_max));
  const double least = FromScale(method, y_min - reach - slack);
  const double most = FromScale(method, y_max + reach + slack);
  if (!(lo >= least * (1 - 1e-12) - 1e-300) || !(hi <= most * (1 + 1e-12) + 1e-300)) {
    out.push_back("interval [" + num(lo) + ", " + num(hi) + "] (" + method +
                  ") beyond the values widened by " + num(kBoundRangeFactor) + " x their range");
  }
  return out;
}

std::map<std::string, double> CellScalars(const CellDocument& cell) {
  std::map<std::string, double> out;
  const json& metrics = cell.metrics;
  if (!metrics.is_object() || !metrics.contains("summary") || !metrics.at("summary").is_object()) {
    return out;
  }
  for (const auto& [name, value] : metrics.at("summary").items()) {
    if (value.is_number() && std::isfinite(value.get<double>())) out[name] = value.get<double>();
  }
  return out;
}

std::optional<GroupMetric> RatioOverTrials(const std::string& name,
                                           std::span<const CellDocument* const> cells) {
  std::vector<double> sq_error, truth;
  for (const CellDocument* c : cells) {
    const json* components = nullptr;
    if (c->metrics.is_object() && c->metrics.contains("estimates") &&
        c->metrics.at("estimates").is_object() && c->metrics.at("estimates").contains(name)) {
      components = &c->metrics.at("estimates").at(name);
    }
    if (components == nullptr || !components->is_object() ||
        !components->value("sq_error", json()).is_number() ||
        !components->value("truth", json()).is_number()) {
      return std::nullopt;
    }
    sq_error.push_back(components->at("sq_error").get<double>());
    truth.push_back(components->at("truth").get<double>());
  }
  // Σ err² and Σ (π − π̄)² over the cells `idx` (with repetition)
  const auto sums = [&](std::span<const std::size_t> idx) {
    double mean = 0.0;
    for (const std::size_t i : idx) mean += truth[i];
    mean /= static_cast<double>(idx.size());
    double num = 0.0, den = 0.0;
    for (const std::size_t i : idx) {
      num += sq_error[i];
      den += (truth[i] - mean) * (truth[i] - mean);
    }
    return std::make_pair(num, den);
  };
  std::vector<std::size_t> all(cells.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  if (all.empty()) return std::nullopt;
  const auto [num_all, den_all] = sums(all);
  if (!(den_all > 0.0) || !std::isfinite(num_all / den_all)) return std::nullopt;
  GroupMetric m;
  m.mean = num_all / den_all;
  m.n = m.n_seeds = static_cast<int>(cells.size());
  // too few trials for an interval
  if (m.n_seeds < kMinTrialsForRatio) {
    m.std.reset();
    NoInterval(&m, "n too small");
    return m;
  }
  // the bootstrap over resamples with a truth spread
  const double min_spread = kTruthSpreadTolerance * den_all;
  const auto ratio = [&](std::span<const std::size_t> idx) {
    const auto [num, den] = sums(idx);
    return den >= min_spread ? num / den : std::numeric_limits<double>::quiet_NaN();
  };
  const stats::BootstrapInterval ci =
      stats::Bootstrap(cells.size(), ratio, kBootstrapResamples, kBootstrapSeed);
  m.resamples = kBootstrapResamples;
  m.resamples_skipped = kBootstrapResamples - ci.resamples;
  if (2 * ci.resamples < kBootstrapResamples) {
    m.std.reset();
    NoInterval(&m, "degenerate truth spread");
    return m;
  }
  m.std = ci.std;
  m.ci95 = std::make_pair(ci.lo, ci.hi);
  m.ci_method = "bootstrap_percentile";
  m.ci_of = "ratio";
  return m;
}

// ---------------------------------------------------------------------------------------------
// The kOverSwitches reduction (adaptation after load switches): pooled over the group's
// (seed, switch) pairs, read from each cell's metrics.segments

std::map<std::string, GroupMetric> OverSwitches(std::span<const CellDocument* const> cells) {
  // per cell: the recovered times, the censored observation lengths, the log ratios
  struct PerCell {
    std::vector<double> recovered, censored_at, log_ratio;
  };
  std::vector<PerCell> per_cell;
  for (const CellDocument* c : cells) {
    PerCell p;
    const json* segments = nullptr;
    if (c->metrics.is_object() && c->metrics.contains("segments")) {
      segments = &c->metrics.at("segments");
    }
    if (segments != nullptr && segments->is_array()) {
      for (const json& seg : *segments) {
        if (!seg.is_object()) continue;
        const json t = seg.value("adaptation_time", json());
        if (t.is_number()) {
          (seg.value("censored", json(false)) == true ? p.censored_at : p.recovered)
              .push_back(t.get<double>());
        }
        const json r = seg.value("switch_error_ratio", json());
        if (r.is_number() && r.get<double>() > 0.0)
          p.log_ratio.push_back(std::log(r.get<double>()));
      }
    }
    per_cell.push_back(std::move(p));
  }
  // a statistic over the cells `idx` (with repetition): sum of a / sum of b
  using Sums = std::pair<double, double>;
  const auto pooled = [&](const std::function<Sums(const PerCell&)>& sums) {
    return [&per_cell, sums](std::span<const std::size_t> idx) {
      double a = 0.0, b = 0.0;
      for (const std::size_t i : idx) {
        const Sums s = sums(per_cell[i]);
        a += s.first;
        b += s.second;
      }
      return b > 0.0 ? a / b : std::numeric_limits<double>::quiet_NaN();
    };
  };
  const auto sum = [](const std::vector<double>& v) {
    double s = 0.0;
    for (const double x : v) s += x;
    return s;
  };
  const auto time_stat = pooled([&](const PerCell& p) {
    return Sums{sum(p.recovered), static_cast<double>(p.recovered.size())};
  });
  const auto recovered_stat = pooled([](const PerCell& p) {
    return Sums{static_cast<double>(p.recovered.size()),
                static_cast<double>(p.recovered.size() + p.censored_at.size())};
  });
  const auto log_ratio_stat = pooled([&](const PerCell& p) {
    return Sums{sum(p.log_ratio), static_cast<double>(p.log_ratio.size())};
  });
  std::vector<std::size_t> all(per_cell.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  int recovered = 0, censored = 0, ratios = 0;
  double censored_at = std::numeric_limits<double>::infinity();
  for (const PerCell& p : per_cell) {
    recovered += static_cast<int>(p.recovered.size());
    censored += static_cast<int>(p.censored_at.size());
    ratios += static_cast<int>(p.log_ratio.size());
    for (const double t : p.censored_at) censored_at = std::min(censored_at, t);
  }
  // the value with a percentile bootstrap interval over the cells (the seeds: the switches of
  // one episode are not independent), which stays in the statistic's domain
  // (n: the pairs; n_seeds: the cells; n_distinct: the cells' distinct values of the statistic;
  // no interval from fewer than kMinSeedsForInterval cells or from cells that are copies)
  const auto with_interval = [&](const stats::ResampleStatistic& stat, int n,
                                 const std::function<double(double)>& map, const char* of) {
    GroupMetric m;
    m.n = n;
    m.n_seeds = static_cast<int>(per_cell.size());
    std::vector<double> per_cell_values;
    for (std::size_t i = 0; i < per_cell.size(); ++i) {
      const std::size_t one[] = {i};
      const double v = stat(one);
      if (std::isfinite(v)) per_cell_values.push_back(v);
    }
    m.n_distinct = DistinctCount(per_cell_values);
    const double value = stat(all);
    if (!std::isfinite(value)) {
      m.std.reset();
      NoInterval(&m, "no recovered switch");
      return m;
    }
    m.mean = map(value);
    if (m.n_seeds < kMinSeedsForInterval) {
      NoInterval(&m, "n too small");
      return m;
    }
    if (m.n_distinct <= 1 && per_cell_values.size() == per_cell.size()) {
      NoInterval(&m, "identical seeds");
      return m;
    }
    const stats::BootstrapInterval ci =
        stats::Bootstrap(per_cell.size(), stat, kBootstrapResamples, kBootstrapSeed);
    if (ci.resamples == 0) {
      NoInterval(&m, "no finite resample");
      return m;
    }
    m.ci95 = std::make_pair(map(ci.lo), map(ci.hi));
    m.std = ci.std;
    m.ci_method = "bootstrap_percentile";
    m.ci_of = of;
    m.ci_note.reset();
    m.resamples = kBootstrapResamples;
    m.resamples_skipped = kBootstrapResamples - ci.resamples;
    return m;
  };
  const auto identity = [](double x) { return x; };
  std::map<std::string, GroupMetric> out;
  if (recovered + censored == 0) return out;
  out["adaptation_time"] = with_interval(time_stat, recovered, identity, "mean");
  out["adaptation_recovered"] =
      with_interval(recovered_stat, recovered + censored, identity, "share");
  if (censored > 0) {
    GroupMetric m;
    m.mean = censored_at;
    m.n = censored;
    m.n_seeds = static_cast<int>(per_cell.size());
    m.n_distinct = 1;
    NoInterval(&m, "a bound of censored times");
    out["adaptation_censored_at"] = m;
  }
  if (ratios > 0) {
    out["switch_error_ratio"] = with_interval(
        log_ratio_stat, ratios, [](double x) { return std::exp(x); }, "geometric_mean");
  }
  return out;
}

// ---------------------------------------------------------------------------------------------

SummaryDocument Summarize(std::span<const CellDocument> cells, const json& sweep_name,
                          const json& sweep_id) {
  struct Group {
    CellLabels labels;
    int ok = 0, diverged = 0, failed = 0;
    std::vector<std::uint64_t> seeds;
    std::map<std::string, std::vector<double>> values;
    std::map<std::string, std::vector<const CellDocument*>> cells;  // that gave each value
    std::vector<const CellDocument*> ok_cells;                      // for OverSwitches
  };
  std::vector<Group> groups;
  std::map<std::tuple<std::string, std::string, std::string, std::string>, std::size_t> index;
  SummaryDocument s;
  s.sweep = sweep_name;
  s.sweep_id = sweep_id;
  s.total = static_cast<int>(cells.size());
  for (const CellDocument& doc : cells) {
    // the group of this cell
    const CellLabels& l = doc.labels;
    const auto key = std::make_tuple(l.robot, l.method, l.load, l.noise);
    auto it = index.find(key);
    if (it == index.end()) {
      it = index.emplace(key, groups.size()).first;
      groups.push_back(Group{l, 0, 0, 0, {}, {}, {}, {}});
    }
    Group& g = groups[it->second];
    g.seeds.push_back(doc.seed);
    const CellBrief brief{doc.id, doc.labels, doc.seed, doc.error};
    if (doc.status == "failed") {
      ++g.failed;
      ++s.failed;
      s.failed_cells.push_back(brief);
      continue;
    }
    if (doc.status == "diverged") {
      ++g.diverged;
      ++s.diverged;
      s.diverged_cells.push_back(brief);
      continue;
    }
    // the scalar metrics of a finished cell
    ++g.ok;
    ++s.ok;
    g.ok_cells.push_back(&doc);
    for (const auto& [name, value] : CellScalars(doc)) {
      g.values[name].push_back(value);
      g.cells[name].push_back(&doc);
    }
  }
  for (const Group& g : groups) {
    SummaryGroup out{g.labels, g.ok, g.diverged, g.failed, g.seeds, {}};
    for (const auto& [name, values] : g.values) {
      const MetricInfo* info = FindMetric(name);
      std::optional<GroupMetric> m;
      if (info != nullptr && info->group_reduction == GroupReduction::kRatioOverTrials) {
        m = RatioOverTrials(name, g.cells.at(name));
      }
      if (info != nullptr && info->group_reduction == GroupReduction::kOverSwitches) continue;
      if (!m) m = MeanOverSeeds(values, info != nullptr ? info->domain : Domain::kReal);
      // seeds that all gave the same value are one run
      m->n_distinct = DistinctCount(values);
      if (m->n_distinct == 1) {
        m->n = 1;
        NoInterval(&*m, m->n_seeds > 1 ? "identical seeds" : "n too small");
      }
      out.metrics[name] = *m;
    }
    for (auto& [name, m] : OverSwitches(g.ok_cells)) out.metrics[name] = std::move(m);
    s.groups.push_back(std::move(out));
  }
  return s;
}

std::vector<NotApplicableGroup> NotApplicableGroups(const nlohmann::json& entries) {
  std::vector<NotApplicableGroup> out;
  std::map<std::string, std::size_t> index;
  for (const nlohmann::json& e : entries) {
    const CellLabels l{e.at("robot").get<std::string>(), e.at("method").get<std::string>(),
                       e.at("load").get<std::string>(), e.at("noise").get<std::string>()};
    const std::string key = l.robot + "\n" + l.method + "\n" + l.load + "\n" + l.noise;
    auto it = index.find(key);
    if (it == index.end()) {
      it = index.emplace(key, out.size()).first;
      out.push_back({l, e.at("reason").get<std::string>(), {}});
    }
    if (e.contains("seed") && e.at("seed").is_number_unsigned()) {
      out[it->second].seeds.push_back(e.at("seed").get<std::uint64_t>());
    }
  }
  return out;
}

}  // namespace adb::results
