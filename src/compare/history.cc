#include "compare/history.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <tuple>

#include "common/config_error.h"
#include "common/json_io.h"
#include "common/rng.h"
#include "stats/gate.h"
#include "stats/stats.h"

namespace adb::compare {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// midranks (1-based) of x
std::vector<double> Ranks(const std::vector<double>& x) {
  std::vector<std::size_t> order(x.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return x[a] < x[b]; });
  std::vector<double> r(x.size());
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && x[order[j + 1]] == x[order[i]]) ++j;
    const double mid = 0.5 * static_cast<double>(i + j) + 1.0;
    for (std::size_t k = i; k <= j; ++k) r[order[k]] = mid;
    i = j + 1;
  }
  return r;
}

// the best split of ranks r by the standardised Mann–Whitney statistic: {score, k}
std::pair<double, int> BestSplit(const std::vector<double>& r, int min_size) {
  const int n = static_cast<int>(r.size());
  double best = -1.0;
  int best_k = 0;
  double prefix = 0.0;
  for (int k = 1; k < n; ++k) {
    prefix += r[k - 1];
    if (k < min_size || n - k < min_size) continue;
    const double n1 = k, n2 = n - k;
    const double u = prefix - n1 * (n1 + 1.0) / 2.0;
    const double sd = std::sqrt(n1 * n2 * (n + 1.0) / 12.0);
    const double score = std::abs(u - n1 * n2 / 2.0) / sd;
    if (score > best + 1e-12) {
      best = score;
      best_k = k;
    }
  }
  return {best, best_k};
}

void Segment(const std::vector<double>& x, int lo, int hi, const ChangePointOptions& o,
             std::vector<ChangePoint>* out) {
  const int n = hi - lo;
  if (n < 2 * o.min_size) return;
  const std::vector<double> seg(x.begin() + lo, x.begin() + hi);
  std::vector<double> r = Ranks(seg);
  const auto [score, k] = BestSplit(r, o.min_size);
  if (k == 0 || score <= 0.0) return;
  // the permutation distribution of the best score
  Rng rng(o.seed * 1000003u + static_cast<std::uint64_t>(lo) * 7919u +
          static_cast<std::uint64_t>(hi));
  int at_least = 0;
  for (int b = 0; b < o.permutations; ++b) {
    Shuffle(r.begin(), r.end(), &rng);
    if (BestSplit(r, o.min_size).first >= score - 1e-9) ++at_least;
  }
  const double p = (1.0 + at_least) / (1.0 + o.permutations);
  const double before = stats::Median({seg.begin(), seg.begin() + k});
  const double after = stats::Median({seg.begin() + k, seg.end()});
  const bool large =
      before != 0.0 ? stats::AtLeastMinEffect((after - before) / std::abs(before), o.min_effect)
                    : after != 0.0;
  if (!(p < o.alpha) || !large) return;
  out->push_back(ChangePoint{lo + k, before, after, p});
  Segment(x, lo, lo + k, o, out);
  Segment(x, lo + k, hi, o, out);
}

std::string StringOr(const json& j, const char* key) {
  return j.is_object() && j.value(key, json()).is_string() ? j.at(key).get<std::string>() : "";
}

}  // namespace

std::vector<ChangePoint> ChangePoints(const std::vector<double>& x, const ChangePointOptions& o) {
  std::vector<ChangePoint> out;
  for (double v : x) {
    if (!std::isfinite(v)) throw std::invalid_argument("ChangePoints: non-finite value");
  }
  Segment(x, 0, static_cast<int>(x.size()), o, &out);
  std::sort(out.begin(), out.end(),
            [](const ChangePoint& a, const ChangePoint& b) { return a.index < b.index; });
  return out;
}

std::vector<HistoryEntry> LoadHistory(const fs::path& root, std::vector<std::string>* skipped) {
  std::error_code ec;
  if (!fs::is_directory(root, ec))
    throw ConfigError(root.string(), "", "no such history directory");
  std::vector<fs::path> dirs;
  for (const fs::directory_entry& e : fs::directory_iterator(root)) {
    const std::string name = e.path().filename().string();
    if (e.is_directory() && name.find('_') != std::string::npos && name[0] != '.') {
      dirs.push_back(e.path());
    }
  }
  std::sort(dirs.begin(), dirs.end());
  std::vector<HistoryEntry> entries;
  for (const fs::path& dir : dirs) {
    const fs::path nightly_file = dir / "nightly.json";
    if (!fs::is_regular_file(nightly_file, ec)) {
      if (skipped != nullptr) skipped->push_back(dir.filename().string() + " (no nightly.json)");
      continue;
    }
    HistoryEntry e;
    e.name = dir.filename().string();
    e.dir = dir;
    e.nightly = ReadJsonFile(nightly_file);
    if (!e.nightly.is_object()) throw ConfigError(nightly_file.string(), "", "must be an object");
    for (const char* key : {"commit", "date"}) {
      if (!e.nightly.value(key, json()).is_string()) {
        throw ConfigError(nightly_file.string(), key, "missing or not a string");
      }
    }
    e.commit = StringOr(e.nightly, "commit");
    e.date = StringOr(e.nightly, "date");
    e.subject = StringOr(e.nightly, "subject");
    e.dirty = e.nightly.value("dirty", false) == true;
    if (fs::is_directory(dir / "results", ec)) {
      e.results = LoadResultSet(dir / "results");
      e.has_results = true;
    }
    if (fs::is_directory(dir / "bench", ec)) {
      std::vector<fs::path> files;
      for (const fs::directory_entry& f : fs::directory_iterator(dir / "bench")) {
        if (f.is_regular_file() && f.path().extension() == ".json") files.push_back(f.path());
      }
      std::sort(files.begin(), files.end());
      for (const fs::path& f : files) e.bench.emplace_back(f.stem().string(), LoadBenchSet(f));
    }
    entries.push_back(std::move(e));
  }
  return entries;
}

HistoryModel BuildHistory(std::vector<HistoryEntry> entries, const CompareOptions& options,
                          const std::vector<CounterSpec>& counters,
                          const ChangePointOptions& cp_options) {
  ValidateOptions(options);
  HistoryModel m;
  m.entries = std::move(entries);
  m.options = options;
  using Key = std::tuple<std::string, std::string, std::string,
                         std::string>;  // kind, source, item, quantity
  std::map<Key, std::size_t> index;
  auto point = [&](const Key& key, const std::string& unit, Direction dir, int entry,
                   std::vector<double> values) {
    auto it = index.find(key);
    if (it == index.end()) {
      it = index.emplace(key, m.series.size()).first;
      HistorySeries s;
      std::tie(s.kind, s.source, s.item, s.quantity) = key;
      s.unit = unit;
      s.direction = dir;
      m.series.push_back(std::move(s));
    }
    HistoryPoint p;
    p.entry = entry;
    p.median = stats::Median(values);
    p.values = std::move(values);
    m.series[it->second].points.push_back(std::move(p));
  };

  // the values of every series, entry by entry
  for (int i = 0; i < static_cast<int>(m.entries.size()); ++i) {
    const HistoryEntry& e = m.entries[i];
    if (e.has_results) {
      std::map<std::pair<std::string, std::string>, std::vector<double>> values;
      std::vector<std::pair<std::string, std::string>> order;
      for (const CellRecord& c : e.results.cells) {
        const std::string group = c.robot + " " + c.method + " " + c.load + " " + c.noise;
        for (const auto& [metric, v] : c.scalars) {
          auto [it, inserted] = values.try_emplace({group, metric});
          if (inserted) order.push_back({group, metric});
          it->second.push_back(v);
        }
      }
      for (const auto& k : order) {
        point({"metric", "results", k.first, k.second}, "", MetricDirection(k.second), i,
              values.at(k));
      }
    }
    for (const auto& [stem, set] : e.bench) {
      for (const BenchRecord& b : set.benchmarks) {
        if (!b.error.empty()) continue;
        std::vector<std::pair<std::string, Direction>> quantities = {
            {"real_time", Direction::kLowerBetter}, {"cpu_time", Direction::kLowerBetter}};
        for (const CounterSpec& c : counters) quantities.emplace_back(c.name, c.direction);
        for (const auto& [q, dir] : quantities) {
          const auto v = b.values.find(q);
          if (v == b.values.end() || v->second.empty()) continue;
          point({"bench", stem, b.name, q}, q == "real_time" || q == "cpu_time" ? "ns" : "", dir, i,
                v->second);
        }
      }
    }
  }

  // the compare test between consecutive entries marks each step
  auto mark = [&](const Report& r, const std::string& kind, const std::string& source, int entry) {
    for (const Item& item : r.items) {
      for (const Comparison& c : item.comparisons) {
        const auto it = index.find({kind, source, item.name, c.quantity});
        if (it == index.end()) continue;
        for (HistoryPoint& p : m.series[it->second].points) {
          if (p.entry != entry) continue;
          p.verdict = c.verdict;
          p.p_value = c.p_value;
          p.rel_change = c.rel_change;
        }
      }
    }
  };
  m.step_counts.assign(m.entries.size(), json(nullptr));
  for (std::size_t i = 1; i < m.entries.size(); ++i) {
    const HistoryEntry& a = m.entries[i - 1];
    const HistoryEntry& b = m.entries[i];
    json counts = {{"regressed", 0},         {"improved", 0},  {"unchanged", 0},
                   {"insufficient_data", 0}, {"identical", 0}, {"inconclusive", 0},
                   {"different_config", 0}};
    auto add = [&](const Report& r) {
      counts["regressed"] = counts["regressed"].get<int>() + r.regressed;
      counts["improved"] = counts["improved"].get<int>() + r.improved;
      counts["unchanged"] = counts["unchanged"].get<int>() + r.unchanged;
      counts["insufficient_data"] = counts["insufficient_data"].get<int>() + r.insufficient;
      counts["identical"] = counts["identical"].get<int>() + r.identical;
      counts["inconclusive"] = counts["inconclusive"].get<int>() + r.inconclusive;
      counts["different_config"] =
          counts["different_config"].get<int>() + static_cast<int>(r.different_config.size());
    };
    if (a.has_results && b.has_results) {
      const Report r = CompareResultSets(a.results, b.results, options);
      mark(r, "metric", "results", static_cast<int>(i));
      add(r);
    }
    for (const auto& [stem, nb] : b.bench) {
      for (const auto& [stem_a, na] : a.bench) {
        if (stem_a != stem) continue;
        const Report r = CompareBenchSets(na, nb, counters, options);
        mark(r, "bench", stem, static_cast<int>(i));
        add(r);
      }
    }
    m.step_counts[i] = counts;
  }

  // change points over each series' medians
  for (HistorySeries& s : m.series) {
    std::vector<double> medians;
    for (const HistoryPoint& p : s.points) medians.push_back(p.median);
    s.change_points = ChangePoints(medians, cp_options);
  }
  return m;
}

json ToJson(const HistoryModel& m) {
  auto num = [](double x) { return std::isfinite(x) ? json(x) : json(nullptr); };
  json entries = json::array();
  for (std::size_t i = 0; i < m.entries.size(); ++i) {
    const HistoryEntry& e = m.entries[i];
    json bench = json::array();
    for (const auto& [stem, set] : e.bench) bench.push_back(stem);
    entries.push_back({{"name", e.name},
                       {"commit", e.commit},
                       {"date", e.date},
                       {"subject", e.subject},
                       {"dirty", e.dirty},
                       {"results", e.has_results},
                       {"bench", bench},
                       {"step", m.step_counts[i]}});
  }
  json series = json::array();
  for (const HistorySeries& s : m.series) {
    json points = json::array(), cps = json::array();
    for (const HistoryPoint& p : s.points) {
      points.push_back({{"entry", p.entry},
                        {"median", num(p.median)},
                        {"values", p.values},
                        {"verdict", ToString(p.verdict)},
                        {"p_value", p.p_value},
                        {"rel_change", num(p.rel_change)}});
    }
    for (const ChangePoint& c : s.change_points) {
      cps.push_back({{"index", c.index},
                     {"entry", s.points[c.index].entry},
                     {"before", c.before},
                     {"after", c.after},
                     {"p_value", c.p_value}});
    }
    series.push_back({{"kind", s.kind},
                      {"source", s.source},
                      {"item", s.item},
                      {"quantity", s.quantity},
                      {"unit", s.unit},
                      {"direction", ToString(s.direction)},
                      {"points", points},
                      {"change_points", cps}});
  }
  return json{{"entries", entries},
              {"skipped", m.skipped},
              {"alpha", m.options.alpha},
              {"min_effect", m.options.min_effect},
              {"series", series}};
}

}  // namespace adb::compare
