#include "results/summary.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <tuple>
#include <vector>

#include "stats/stats.h"

namespace adb::results {
namespace {

using nlohmann::json;

GroupMetric MeanStudentT(const std::vector<double>& values) {
  const stats::SampleStats s = stats::ComputeStats(values);
  return GroupMetric{s.mean, s.std, std::make_pair(s.ci_lo, s.ci_hi), s.n};
}

}  // namespace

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
  // Σ err² / Σ (π − π̄)² over the cells `idx` (with repetition)
  const auto ratio = [&](std::span<const std::size_t> idx) {
    double mean = 0.0;
    for (const std::size_t i : idx) mean += truth[i];
    mean /= static_cast<double>(idx.size());
    double num = 0.0, den = 0.0;
    for (const std::size_t i : idx) {
      num += sq_error[i];
      den += (truth[i] - mean) * (truth[i] - mean);
    }
    return den > 0.0 ? num / den : std::numeric_limits<double>::quiet_NaN();
  };
  std::vector<std::size_t> all(cells.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  const double value = all.empty() ? std::numeric_limits<double>::quiet_NaN() : ratio(all);
  if (!std::isfinite(value)) return std::nullopt;
  const stats::BootstrapInterval ci =
      stats::Bootstrap(cells.size(), ratio, kBootstrapResamples, kBootstrapSeed);
  GroupMetric m;
  m.mean = value;
  m.std = ci.std;
  m.ci95 = ci.resamples > 0 ? std::make_pair(ci.lo, ci.hi) : std::make_pair(value, value);
  m.n = static_cast<int>(cells.size());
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
  const auto with_interval = [&](const stats::ResampleStatistic& stat, int n,
                                 const std::function<double(double)>& map) {
    GroupMetric m;
    m.n = n;
    const double value = stat(all);
    if (!std::isfinite(value)) return m;
    m.mean = map(value);
    const stats::BootstrapInterval ci =
        stats::Bootstrap(per_cell.size(), stat, kBootstrapResamples, kBootstrapSeed);
    if (per_cell.size() > 1 && ci.resamples > 0) {
      m.ci95 = std::make_pair(map(ci.lo), map(ci.hi));
      m.std = ci.std;
    }
    return m;
  };
  const auto identity = [](double x) { return x; };
  std::map<std::string, GroupMetric> out;
  if (recovered + censored == 0) return out;
  out["adaptation_time"] = with_interval(time_stat, recovered, identity);
  out["adaptation_recovered"] = with_interval(recovered_stat, recovered + censored, identity);
  if (censored > 0) {
    GroupMetric m;
    m.mean = censored_at;
    m.n = censored;
    out["adaptation_censored_at"] = m;
  }
  if (ratios > 0) {
    out["switch_error_ratio"] =
        with_interval(log_ratio_stat, ratios, [](double x) { return std::exp(x); });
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
      out.metrics[name] = m ? *m : MeanStudentT(values);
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
