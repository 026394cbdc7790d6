#include "compare/compare.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <sstream>
#include <tuple>

#include "common/config_error.h"
#include "common/json_io.h"
#include "compare/format.h"
#include "results/metric_registry.h"
#include "results/result_dir.h"
#include "results/summary.h"
#include "stats/stats.h"

namespace adb::compare {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string Number(double x) {
  if (std::isnan(x)) return "n/a";
  return Fmt("%.4g", x);
}

// the cost ratio of a comparison (> 1 is worse), or nullopt when it has none
std::optional<double> CostRatio(const Comparison& c) {
  if (c.verdict == Verdict::kInsufficientData || c.verdict == Verdict::kInconclusive ||
      c.direction == Direction::kUnknown) {
    return std::nullopt;
  }
  if (!(c.ratio > 0.0) || !std::isfinite(c.ratio)) return std::nullopt;
  return c.direction == Direction::kLowerBetter ? c.ratio : 1.0 / c.ratio;
}

void Count(Verdict v, Report* r) {
  switch (v) {
    case Verdict::kImproved:
      ++r->improved;
      break;
    case Verdict::kRegressed:
      ++r->regressed;
      break;
    case Verdict::kUnchanged:
      ++r->unchanged;
      break;
    case Verdict::kInsufficientData:
      ++r->insufficient;
      break;
    case Verdict::kChanged:
      ++r->changed;
      break;
    case Verdict::kIdentical:
      ++r->identical;
      break;
    case Verdict::kInconclusive:
      ++r->inconclusive;
      break;
  }
}

// with options.fdr: Benjamini–Hochberg adjusted p over the comparisons that could reach alpha;
// a change whose q is not below alpha is inconclusive
void ApplyFdr(Report* r) {
  std::vector<Comparison*> tested;
  for (Item& item : r->items) {
    for (Comparison& c : item.comparisons) {
      c.q_value = c.p_value;
      if (c.min_p < r->options.alpha && c.verdict != Verdict::kIdentical) tested.push_back(&c);
    }
  }
  if (!r->options.fdr || tested.empty()) return;
  std::sort(tested.begin(), tested.end(),
            [](const Comparison* a, const Comparison* b) { return a->p_value < b->p_value; });
  const double m = static_cast<double>(tested.size());
  double running = 1.0;
  for (std::size_t i = tested.size(); i-- > 0;) {
    running = std::min(running, tested[i]->p_value * m / static_cast<double>(i + 1));
    tested[i]->q_value = running;
  }
  for (Comparison* c : tested) {
    if (stats::IsChange(c->verdict) && !r->options.fail_on_effect &&
        !(c->q_value < r->options.alpha)) {
      c->verdict = Verdict::kInconclusive;
      c->note = "not significant after the false-discovery-rate adjustment (q " +
                Number(c->q_value) + ")";
    }
  }
}

// totals, the geometric mean (a figure) and the one verdict
void Finish(Report* r) {
  ApplyFdr(r);
  double log_sum = 0.0;
  int n = 0;
  stats::Tally tally;
  for (const Item& item : r->items) {
    for (const Comparison& c : item.comparisons) {
      Count(c.verdict, r);
      tally.Add(c.verdict);
      if (const auto ratio = CostRatio(c)) {
        log_sum += std::log(*ratio);
        ++n;
      }
    }
    for (const StatusChange& s : item.status_changes) {
      Count(s.verdict, r);
      tally.Add(s.verdict);
    }
  }
  r->geomean_n = n;
  r->geomean = n > 0 ? std::exp(log_sum / n) : 1.0;
  r->verdict = stats::DecideSet(tally);
  // what the verdict leaves out, or why there is none
  const std::size_t compared = r->items.size() - r->different_config.size();
  const char* what = r->kind == "bench" ? "benchmark" : "group";
  if (r->verdict == stats::SetVerdict::kNotComparable) {
    if (r->items.empty()) {
      r->verdict_note = std::string("no ") + what + " in common";
    } else if (compared == 0) {
      r->verdict_note = "every " + std::string(what) + " in common ran a different configuration";
    } else {
      r->verdict_note = "no quantity in common";
    }
  } else if (!r->different_config.empty()) {
    r->verdict_note = std::to_string(r->different_config.size()) +
                      " groups of different configurations not compared";
  }
}

const json& Field(const json& j, const char* key, const std::string& file,
                  const std::string& path) {
  if (!j.is_object() || !j.contains(key)) {
    throw ConfigError(file, path.empty() ? key : path + "." + key, "missing");
  }
  return j.at(key);
}

std::string StringField(const json& j, const char* key, const std::string& file,
                        const std::string& path) {
  const json& v = Field(j, key, file, path);
  if (!v.is_string()) {
    throw ConfigError(file, path.empty() ? key : path + "." + key,
                      "must be a string, got " + v.dump());
  }
  return v.get<std::string>();
}

// the commit and start time of a result set, from its first cell that has them
json ResultMeta(const std::vector<results::CellFile>& cells) {
  json meta = {{"commit", nullptr}, {"dirty", nullptr}, {"start_time", nullptr}};
  for (const results::CellFile& c : cells) {
    const json& m = c.doc.meta;
    if (!m.is_object()) continue;
    const json git = m.value("git", json::object());
    if (git.is_object() && git.value("commit", json()).is_string()) {
      meta["commit"] = git.at("commit");
      meta["dirty"] = git.value("dirty", json());
      meta["start_time"] = m.value("start_time", json());
      break;
    }
  }
  return meta;
}

}  // namespace

const char* ToString(Direction d) {
  switch (d) {
    case Direction::kLowerBetter:
      return "lower";
    case Direction::kHigherBetter:
      return "higher";
    case Direction::kUnknown:
      return "unknown";
  }
  return "unknown";
}

const char* ToString(Verdict v) { return stats::VerdictName(v); }

Direction MetricDirection(std::string_view metric) {
  switch (results::MetricDirection(metric)) {
    case results::Direction::kLowerBetter:
      return Direction::kLowerBetter;
    case results::Direction::kHigherBetter:
      return Direction::kHigherBetter;
    case results::Direction::kNone:
      return Direction::kUnknown;
  }
  return Direction::kUnknown;
}

void ValidateOptions(const CompareOptions& options) {
  if (!(options.alpha > 0.0 && options.alpha < 1.0)) {
    throw ConfigError("", "--alpha", "must be in (0, 1), got " + Number(options.alpha));
  }
  if (!(options.min_effect >= 0.0) || !std::isfinite(options.min_effect)) {
    throw ConfigError("", "--min-effect", "must be >= 0, got " + Number(options.min_effect));
  }
}

Comparison CompareSamples(std::string quantity, Direction direction, std::vector<double> base,
                          std::vector<double> next, const CompareOptions& options, bool paired) {
  Comparison c;
  c.quantity = std::move(quantity);
  c.direction = direction;
  c.base = std::move(base);
  c.next = std::move(next);
  c.base_median = stats::Median(c.base);
  c.new_median = stats::Median(c.next);
  c.base_mean =
      c.base.empty() ? std::numeric_limits<double>::quiet_NaN() : stats::ComputeStats(c.base).mean;
  c.new_mean =
      c.next.empty() ? std::numeric_limits<double>::quiet_NaN() : stats::ComputeStats(c.next).mean;
  // the gate's verdict (stats/gate.h)
  const stats::GateOptions gate{options.alpha, options.min_effect, options.fail_on_effect};
  const stats::Decision d = stats::Decide(c.base, c.next, paired, direction, gate);
  c.paired = d.paired;
  c.test_name = d.test;
  c.rel_change = d.rel_change;
  c.ratio = d.ratio;
  c.ratio_lo = d.ratio_lo;
  c.ratio_hi = d.ratio_hi;
  c.p_value = d.p_value;
  c.test = d.mann_whitney;
  c.min_p = d.min_p;
  c.q_value = d.p_value;
  c.beyond_min_effect = d.beyond_min_effect;
  c.verdict = d.verdict;
  c.note = d.note;
  c.base_distinct = d.base_distinct;
  c.new_distinct = d.new_distinct;
  c.one_distinct = d.one_distinct;
  return c;
}

// --- result sets ------------------------------------------------------------------------

ResultSet LoadResultSet(const fs::path& dir) {
  const results::ResultDir in = results::ReadResultDir(dir);
  ResultSet set;
  set.dir = dir;
  for (const results::CellFile& f : in.cells) {
    const results::CellDocument& doc = f.doc;
    CellRecord c;
    c.file = f.file.string();
    c.id = doc.id;
    c.robot = doc.labels.robot;
    c.method = doc.labels.method;
    c.load = doc.labels.load;
    c.noise = doc.labels.noise;
    c.seed = doc.seed;
    c.status = doc.status;
    c.error = doc.error.value_or("");
    if (c.status == "ok") c.scalars = results::CellScalars(doc);
    c.config = doc.config;
    c.bound = results::CellBound(doc);
    set.cells.push_back(std::move(c));
  }
  set.meta = ResultMeta(in.cells);
  for (const fs::path& f : in.foreign) set.foreign.push_back(f.string());
  return set;
}

Report CompareResultSets(const ResultSet& base, const ResultSet& next,
                         const CompareOptions& options) {
  ValidateOptions(options);
  using Key = std::tuple<std::string, std::string, std::string, std::string>;
  struct Side {
    std::map<std::uint64_t, const CellRecord*> by_seed;
  };
  // groups in first-seen order (base first)
  std::vector<Key> order;
  std::map<Key, std::pair<Side, Side>> groups;
  auto add = [&](const ResultSet& set, bool is_base) {
    for (const CellRecord& c : set.cells) {
      const Key key{c.robot, c.method, c.load, c.noise};
      auto it = groups.find(key);
      if (it == groups.end()) {
        it = groups.emplace(key, std::pair<Side, Side>{}).first;
        order.push_back(key);
      }
      (is_base ? it->second.first : it->second.second).by_seed[c.seed] = &c;
    }
  };
  add(base, true);
  add(next, false);

  Report r;
  r.kind = "results";
  r.base_label = base.dir.string();
  r.new_label = next.dir.string();
  r.options = options;
  r.base_meta = base.meta;
  r.new_meta = next.meta;
  for (const ResultSet* set : {&base, &next}) {
    for (const std::string& f : set->foreign) {
      r.notes.push_back("skipped " + f +
                        ": no cell of its result directory (sweep.json does not "
                        "list it)");
    }
  }
  if (base.cells.empty()) r.notes.push_back("the base result set has no cells");
  if (next.cells.empty()) r.notes.push_back("the new result set has no cells");
  for (const Key& key : order) {
    const auto& [b, n] = groups.at(key);
    const std::string name =
        std::get<0>(key) + " " + std::get<1>(key) + " " + std::get<2>(key) + " " + std::get<3>(key);
    if (b.by_seed.empty()) {
      r.only_new.push_back(name);
      continue;
    }
    if (n.by_seed.empty()) {
      r.only_base.push_back(name);
      continue;
    }
    Item item;
    item.name = name;
    item.key = {{"robot", std::get<0>(key)},
                {"method", std::get<1>(key)},
                {"load", std::get<2>(key)},
                {"noise", std::get<3>(key)}};
    // cell counts, seeds on one side, status changes
    auto counts = [](const Side& s) {
      int ok = 0, diverged = 0, failed = 0;
      for (const auto& [seed, c] : s.by_seed) {
        ok += c->status == "ok";
        diverged += c->status == "diverged";
        failed += c->status == "failed";
      }
      return json{{"ok", ok}, {"diverged", diverged}, {"failed", failed}};
    };
    item.base_counts = counts(b);
    item.new_counts = counts(n);
    // a bound when a cell of either side says so (the one rule of results/bounds.h)
    results::MethodBound bound;
    for (const Side* side : {&b, &n}) {
      for (const auto& [seed, c] : side->by_seed) bound = results::CombineBounds(bound, c->bound);
    }
    item.bound = bound.Label();
    // the same configuration on both sides? (the cells of the same seed, else the first cells)
    for (const auto& [seed, bc] : b.by_seed) {
      const auto it = n.by_seed.find(seed);
      if (it == n.by_seed.end()) continue;
      for (std::string& d : stats::ConfigDifferences(bc->config, it->second->config)) {
        if (std::find(item.config_differences.begin(), item.config_differences.end(), d) ==
            item.config_differences.end()) {
          item.config_differences.push_back(std::move(d));
        }
      }
    }
    bool common_seed = false;
    for (const auto& [seed, bc] : b.by_seed) common_seed = common_seed || n.by_seed.count(seed);
    if (!common_seed) {
      item.config_differences = stats::ConfigDifferences(b.by_seed.begin()->second->config,
                                                         n.by_seed.begin()->second->config);
    }
    if (!item.config_differences.empty()) {
      r.different_config.push_back(name);
      r.items.push_back(std::move(item));
      continue;
    }
    // seeds on one side, status changes
    for (const auto& [seed, bc] : b.by_seed) {
      const auto it = n.by_seed.find(seed);
      if (it == n.by_seed.end()) {
        item.only_base.push_back("seed " + std::to_string(seed));
        continue;
      }
      const CellRecord* nc = it->second;
      if (bc->status == nc->status) continue;
      StatusChange s;
      s.what = "seed " + std::to_string(seed);
      s.base_status = bc->status;
      s.new_status = nc->status;
      s.error = nc->status == "ok" ? bc->error : nc->error;
      // ok beats diverged beats failed
      auto rank = [](const std::string& st) { return st == "ok" ? 2 : st == "diverged" ? 1 : 0; };
      s.verdict = rank(nc->status) < rank(bc->status) ? Verdict::kRegressed : Verdict::kImproved;
      item.status_changes.push_back(std::move(s));
    }
    for (const auto& [seed, nc] : n.by_seed) {
      if (b.by_seed.count(seed) == 0) item.only_new.push_back("seed " + std::to_string(seed));
    }
    // the metrics of the finished cells of each side, by seed
    using BySeed = std::map<std::uint64_t, double>;
    std::map<std::string, BySeed> bv, nv;
    for (const auto& [seed, c] : b.by_seed)
      for (const auto& [m, v] : c->scalars) bv[m][seed] = v;
    for (const auto& [seed, c] : n.by_seed)
      for (const auto& [m, v] : c->scalars) nv[m][seed] = v;
    std::set<std::string> metrics;
    for (const auto& [m, v] : bv) metrics.insert(m);
    for (const auto& [m, v] : nv) metrics.insert(m);
    const stats::GateOptions gate{options.alpha, options.min_effect, options.fail_on_effect};
    for (const std::string& m : metrics) {
      const bool in_b = bv.count(m) > 0, in_n = nv.count(m) > 0;
      if (!in_b && item.base_counts.at("ok").get<int>() > 0) {
        item.only_new.push_back(m);
      } else if (!in_n && item.new_counts.at("ok").get<int>() > 0) {
        item.only_base.push_back(m);
      }
      if (!in_b || !in_n) continue;
      // a seed finished on both sides with the metric on one side only (null or absent on
      // the other) is a difference of its own: never averaged away by the seeds in common
      for (const auto& [seed, v] : bv[m]) {
        const auto it = n.by_seed.find(seed);
        if (it != n.by_seed.end() && it->second->status == "ok" && nv[m].count(seed) == 0) {
          item.only_base.push_back(m + " (seed " + std::to_string(seed) + ")");
        }
      }
      for (const auto& [seed, v] : nv[m]) {
        const auto it = b.by_seed.find(seed);
        if (it != b.by_seed.end() && it->second->status == "ok" && bv[m].count(seed) == 0) {
          item.only_new.push_back(m + " (seed " + std::to_string(seed) + ")");
        }
      }
      // paired by seed (same configuration), else unpaired
      stats::SeedDecision sd = stats::DecideBySeed(bv[m], nv[m], true, MetricDirection(m), gate);
      Comparison c = CompareSamples(m, MetricDirection(m), std::move(sd.base), std::move(sd.next),
                                    options, sd.decision.paired);
      c.seeds = std::move(sd.seeds);
      item.comparisons.push_back(std::move(c));
    }
    r.items.push_back(std::move(item));
  }
  Finish(&r);
  return r;
}

Report NotComparable(std::string kind, std::string base_label, std::string new_label,
                     const CompareOptions& options, std::string reason) {
  Report r;
  r.kind = std::move(kind);
  r.base_label = std::move(base_label);
  r.new_label = std::move(new_label);
  r.options = options;
  r.base_meta = r.new_meta = json::object();
  Finish(&r);
  r.verdict_note = std::move(reason);
  return r;
}

// --- Google Benchmark files ---------------------------------------------------------------

CounterSpec ParseCounterSpec(const std::string& text) {
  CounterSpec spec;
  const std::size_t colon = text.rfind(':');
  spec.name = colon == std::string::npos ? text : text.substr(0, colon);
  if (spec.name.empty())
    throw ConfigError("", "--counter", "needs a counter name, got '" + text + "'");
  if (colon == std::string::npos) {
    const std::string rate = "_per_second";
    const bool is_rate = spec.name.size() >= rate.size() &&
                         spec.name.compare(spec.name.size() - rate.size(), rate.size(), rate) == 0;
    spec.direction = is_rate ? Direction::kHigherBetter : Direction::kLowerBetter;
    return spec;
  }
  const std::string dir = text.substr(colon + 1);
  if (dir == "higher") {
    spec.direction = Direction::kHigherBetter;
  } else if (dir == "lower") {
    spec.direction = Direction::kLowerBetter;
  } else {
    throw ConfigError("", "--counter",
                      "direction must be 'higher' or 'lower' (NAME:higher), got '" + dir + "'");
  }
  return spec;
}

BenchSet LoadBenchSet(const fs::path& path) {
  const std::string file = path.string();
  // Google Benchmark writes a key of its context twice when --benchmark_context gives it again
  const json doc = ReadJsonFile(path, DuplicateKeys::kLastWins);
  if (!doc.is_object()) throw ConfigError(file, "", "must be a Google Benchmark JSON object");
  const json& list = Field(doc, "benchmarks", file, "");
  if (!list.is_array()) throw ConfigError(file, "benchmarks", "must be an array");
  BenchSet set;
  set.file = path;
  set.context = doc.value("context", json::object());
  std::map<std::string, std::size_t> index;
  static const std::set<std::string> kNotCounters = {"name",
                                                     "run_name",
                                                     "run_type",
                                                     "repetitions",
                                                     "repetition_index",
                                                     "threads",
                                                     "iterations",
                                                     "real_time",
                                                     "cpu_time",
                                                     "time_unit",
                                                     "family_index",
                                                     "per_family_instance_index",
                                                     "aggregate_name",
                                                     "aggregate_unit",
                                                     "error_occurred",
                                                     "error_message",
                                                     "label",
                                                     "big_o",
                                                     "rms",
                                                     "complexity_n"};
  for (std::size_t i = 0; i < list.size(); ++i) {
    const json& e = list[i];
    const std::string where = "benchmarks[" + std::to_string(i) + "]";
    if (!e.is_object()) throw ConfigError(file, where, "must be an object");
    if (e.value("run_type", std::string("iteration")) == "aggregate") continue;
    const std::string name = e.contains("run_name") ? StringField(e, "run_name", file, where)
                                                    : StringField(e, "name", file, where);
    auto it = index.find(name);
    if (it == index.end()) {
      it = index.emplace(name, set.benchmarks.size()).first;
      set.benchmarks.push_back(BenchRecord{name, {}, 0, {}});
    }
    BenchRecord& b = set.benchmarks[it->second];
    ++b.repetitions;
    if (e.value("error_occurred", false)) {
      b.error = e.value("error_message", std::string("error"));
      continue;
    }
    // the times in ns
    const std::string unit = e.value("time_unit", std::string("ns"));
    double scale = 1.0;
    if (unit == "ns") {
      scale = 1.0;
    } else if (unit == "us") {
      scale = 1e3;
    } else if (unit == "ms") {
      scale = 1e6;
    } else if (unit == "s") {
      scale = 1e9;
    } else {
      throw ConfigError(file, where + ".time_unit", "must be ns, us, ms or s, got '" + unit + "'");
    }
    for (const char* key : {"real_time", "cpu_time"}) {
      const json& v = Field(e, key, file, where);
      if (!v.is_number() || !std::isfinite(v.get<double>())) {
        throw ConfigError(file, where + "." + key, "must be a finite number, got " + v.dump());
      }
      b.values[key].push_back(v.get<double>() * scale);
    }
    // user counters: every other number
    for (const auto& [k, v] : e.items()) {
      if (kNotCounters.count(k) || !v.is_number()) continue;
      if (std::isfinite(v.get<double>())) b.values[k].push_back(v.get<double>());
    }
  }
  return set;
}

Report CompareBenchSets(const BenchSet& base, const BenchSet& next,
                        const std::vector<CounterSpec>& counters, const CompareOptions& options) {
  ValidateOptions(options);
  Report r;
  r.kind = "bench";
  r.base_label = base.file.string();
  r.new_label = next.file.string();
  r.options = options;
  auto meta = [](const BenchSet& s) {
    return json{{"commit", s.context.value("commit", json())},
                {"date", s.context.value("date", json())},
                {"host", s.context.value("host_name", json())}};
  };
  r.base_meta = meta(base);
  r.new_meta = meta(next);
  std::map<std::string, const BenchRecord*> nb;
  for (const BenchRecord& b : next.benchmarks) nb[b.name] = &b;
  std::set<std::string> in_base;
  for (const BenchRecord& b : base.benchmarks) {
    in_base.insert(b.name);
    const auto it = nb.find(b.name);
    if (it == nb.end()) {
      r.only_base.push_back(b.name);
      continue;
    }
    const BenchRecord& n = *it->second;
    Item item;
    item.name = b.name;
    item.key = {{"benchmark", b.name}};
    item.base_counts = {{"repetitions", b.repetitions}};
    item.new_counts = {{"repetitions", n.repetitions}};
    if (b.error.empty() != n.error.empty()) {
      StatusChange s;
      s.what = b.name;
      s.base_status = b.error.empty() ? "ok" : "error";
      s.new_status = n.error.empty() ? "ok" : "error";
      s.error = n.error.empty() ? b.error : n.error;
      s.verdict = n.error.empty() ? Verdict::kImproved : Verdict::kRegressed;
      item.status_changes.push_back(std::move(s));
    }
    auto get = [](const BenchRecord& rec, const std::string& k) {
      const auto v = rec.values.find(k);
      return v == rec.values.end() ? std::vector<double>() : v->second;
    };
    std::vector<std::pair<std::string, Direction>> quantities = {
        {"real_time", Direction::kLowerBetter}, {"cpu_time", Direction::kLowerBetter}};
    for (const CounterSpec& c : counters) quantities.emplace_back(c.name, c.direction);
    for (const auto& [q, dir] : quantities) {
      const std::vector<double> bv = get(b, q), nv = get(n, q);
      if (bv.empty() && nv.empty()) {
        if (q != "real_time" && q != "cpu_time" && b.error.empty() && n.error.empty()) {
          item.notes.push_back("no counter " + q + " on either side");
        }
        continue;
      }
      if (bv.empty()) {
        item.only_new.push_back(q);
        continue;
      }
      if (nv.empty()) {
        item.only_base.push_back(q);
        continue;
      }
      Comparison c = CompareSamples(q, dir, bv, nv, options);
      if (q == "real_time" || q == "cpu_time") c.unit = "ns";
      item.comparisons.push_back(std::move(c));
    }
    r.items.push_back(std::move(item));
  }
  for (const BenchRecord& n : next.benchmarks) {
    if (in_base.count(n.name) == 0) r.only_new.push_back(n.name);
  }
  Finish(&r);
  return r;
}

// --- output ------------------------------------------------------------------------------

namespace {

std::string Label(const Report& r, bool base) {
  const std::string& label = base ? r.base_label : r.new_label;
  const json& meta = base ? r.base_meta : r.new_meta;
  std::string out = label;
  if (meta.is_object() && meta.value("commit", json()).is_string()) {
    out += " (commit " + meta.at("commit").get<std::string>().substr(0, 12);
    if (meta.value("dirty", json()) == json(true)) out += ", dirty";
    out += ")";
  }
  return out;
}

// listed without --all: the changes, and every comparison beyond min effect (with its reason)
bool Listed(const Comparison& c) { return stats::IsChange(c.verdict) || c.beyond_min_effect; }

// the means over the seeds (repetitions), as the summary tables show them
std::string Values(const Comparison& c) {
  return "mean " + Number(c.base_mean) + " -> " + Number(c.new_mean) +
         (c.unit.empty() ? "" : " " + c.unit);
}

// "p 0.012", or "no test" when none ran (one distinct seed)
std::string PText(double p) { return std::isnan(p) ? "no test" : "p " + Fmt("%.3g", p); }

// "ratio 3 [3, 3]" for a paired comparison on log ratios
std::string RatioText(const Comparison& c) {
  if (!c.paired || !std::isfinite(c.ratio_lo)) return "";
  return "ratio " + Number(c.ratio) + " [" + Number(c.ratio_lo) + ", " + Number(c.ratio_hi) + "]";
}

// "2 seeds paired", "3/3 seeds", "1 distinct seed (3 copies per side)", or with one side's
// copies "3 seeds paired (base: 1 distinct seed)"
std::string SampleText(const Comparison& c, const char* unit) {
  const std::string singular = std::string(unit).substr(0, std::string(unit).size() - 1);
  if (c.one_distinct) {
    return "1 distinct " + singular + " (" +
           (c.paired
                ? std::to_string(c.seeds.size()) + " copies per side"
                : std::to_string(c.base.size()) + "/" + std::to_string(c.next.size()) + " copies") +
           ")";
  }
  std::string s =
      c.paired ? std::to_string(c.seeds.size()) + " " + unit + " paired"
               : std::to_string(c.base.size()) + "/" + std::to_string(c.next.size()) + " " + unit;
  if (c.base.size() >= 2 && c.base_distinct == 1) s += " (base: 1 distinct " + singular + ")";
  if (c.next.size() >= 2 && c.new_distinct == 1) s += " (new: 1 distinct " + singular + ")";
  return s;
}

// how many comparisons had insufficient data or were inconclusive, by reason
std::map<std::string, int> Reasons(const Report& r, Verdict v) {
  std::map<std::string, int> reasons;
  for (const Item& item : r.items)
    for (const Comparison& c : item.comparisons)
      if (c.verdict == v) ++reasons[c.note.empty() ? "within the minimum effect" : c.note];
  return reasons;
}

// the items of different configurations, grouped by their differences
std::vector<std::pair<std::string, std::vector<std::string>>> ConfigGroups(const Report& r) {
  std::vector<std::pair<std::string, std::vector<std::string>>> out;
  for (const Item& item : r.items) {
    if (item.config_differences.empty()) continue;
    std::string diff;
    for (std::size_t i = 0; i < item.config_differences.size() && i < 6; ++i) {
      diff += (i ? "; " : "") + item.config_differences[i];
    }
    if (item.config_differences.size() > 6) {
      diff += "; and " + std::to_string(item.config_differences.size() - 6) + " more";
    }
    auto it = std::find_if(out.begin(), out.end(), [&](const auto& g) { return g.first == diff; });
    if (it == out.end()) it = out.insert(out.end(), {diff, {}});
    it->second.push_back(item.name);
  }
  return out;
}

std::string Totals(const Report& r) {
  std::string s = std::to_string(r.regressed) + " regressed, " + std::to_string(r.improved) +
                  " improved, " + std::to_string(r.unchanged) + " unchanged, " +
                  std::to_string(r.insufficient) + " insufficient data";
  if (r.identical > 0) s += ", " + std::to_string(r.identical) + " identical";
  if (r.inconclusive > 0) s += ", " + std::to_string(r.inconclusive) + " inconclusive";
  if (r.changed > 0) s += ", " + std::to_string(r.changed) + " changed (no direction)";
  if (!r.different_config.empty()) {
    s += ", " + std::to_string(r.different_config.size()) +
         " groups not compared (different configurations)";
  }
  return s;
}

// "verdict: regression (12 regressed, 0 improved)"
std::string VerdictLine(const Report& r) {
  std::string s = std::string("verdict: ") + stats::SetVerdictName(r.verdict);
  std::string why;
  switch (r.verdict) {
    case stats::SetVerdict::kRegression:
    case stats::SetVerdict::kImprovement:
    case stats::SetVerdict::kMixed:
      why = std::to_string(r.regressed) + " regressed, " + std::to_string(r.improved) + " improved";
      break;
    case stats::SetVerdict::kIdentical:
      why = "all " + std::to_string(r.identical) + " comparisons have the same value on every seed";
      break;
    case stats::SetVerdict::kUnchanged:
      why = "nothing regressed or improved";
      break;
    case stats::SetVerdict::kNotComparable:
      break;
  }
  if (!r.verdict_note.empty()) why += (why.empty() ? "" : "; ") + r.verdict_note;
  return why.empty() ? s : s + " (" + why + ")";
}

// the geometric-mean cost ratio, a figure
std::string GeomeanLine(const Report& r) {
  if (r.geomean_n == 0) return "geometric-mean cost ratio: n/a (no conclusive comparison)";
  return "geometric-mean cost ratio " + Fmt("%.4f", r.geomean) + " over " +
         std::to_string(r.geomean_n) + " comparisons (new/base, > 1 is worse; a figure, not the " +
         "verdict)";
}

std::string TestsText(const Report& r) {
  std::string s = r.kind == "bench" ? "two-sided Mann-Whitney U"
                                    : "paired t on per-seed log ratios when seeds pair, else "
                                      "two-sided Mann-Whitney U";
  if (r.options.fdr) s += ", false-discovery rate controlled";
  if (r.options.fail_on_effect) s += ", gating on effect size alone";
  return s;
}

}  // namespace

std::string FormatText(const Report& r, bool all) {
  std::ostringstream out;
  out << VerdictLine(r) << "\n\n"
      << "compare " << (r.kind == "bench" ? "benchmarks" : "results")
      << "\n  base: " << Label(r, true) << "\n  new:  " << Label(r, false) << "\n  alpha "
      << Number(r.options.alpha) << " (" << TestsText(r) << "), min effect "
      << Percent(r.options.min_effect).substr(1) << " (a change of at least it counts)\n\n";
  const char* unit = r.kind == "bench" ? "repetitions" : "seeds";
  for (const Item& item : r.items) {
    std::vector<std::string> lines;
    for (const StatusChange& s : item.status_changes) {
      lines.push_back(std::string(ToString(s.verdict)) + "  " + s.what + ": " + s.base_status +
                      " -> " + s.new_status + (s.error.empty() ? "" : " (" + s.error + ")"));
    }
    for (const Comparison& c : item.comparisons) {
      if (!all && !Listed(c)) continue;
      const std::string ratio = RatioText(c);
      std::string line = std::string(ToString(c.verdict)) + "  " + c.quantity + " " + Values(c) +
                         " (" + Percent(c.rel_change) + (ratio.empty() ? "" : ", " + ratio) + ", " +
                         PText(c.p_value) +
                         (r.options.fdr ? ", q " + Fmt("%.3g", c.q_value) : std::string()) + ", " +
                         SampleText(c, unit) + ", " + ToString(c.direction) + " is better)";
      if (!c.note.empty()) line += ": " + c.note;
      lines.push_back(line);
    }
    for (const std::string& s : item.only_base) lines.push_back("missing in new: " + s);
    for (const std::string& s : item.only_new) lines.push_back("missing in base: " + s);
    for (const std::string& s : item.notes) lines.push_back("note: " + s);
    if (lines.empty()) continue;
    out << item.name << (item.bound.empty() ? "" : " [bound: " + item.bound + "]") << "\n";
    for (const std::string& l : lines) out << "  " << l << "\n";
  }
  for (const auto& [diff, names] : ConfigGroups(r)) {
    out << "different configurations, not compared (" << names.size() << " group"
        << (names.size() == 1 ? "" : "s") << ": " << diff << "):";
    for (const std::string& n : names) out << "\n  " << n;
    out << "\n";
  }
  for (const std::string& s : r.only_base) out << "missing in new: " << s << "\n";
  for (const std::string& s : r.only_new) out << "missing in base: " << s << "\n";
  for (const std::string& s : r.notes) out << "note: " << s << "\n";
  for (const Verdict v : {Verdict::kInsufficientData, Verdict::kInconclusive}) {
    for (const auto& [reason, n] : Reasons(r, v)) {
      out << ToString(v) << ": " << n << " comparison" << (n == 1 ? "" : "s") << " (" << reason
          << ")\n";
    }
  }
  if (r.identical > 0) {
    out << "identical: " << r.identical << " comparison" << (r.identical == 1 ? "" : "s")
        << " (the same value on every seed)\n";
  }
  out << "\n" << Totals(r) << "\n" << GeomeanLine(r) << "\n" << VerdictLine(r) << "\n";
  // labels come from sweep files: no control character reaches a terminal or a file
  return TerminalSafeLines(out.str());
}

std::string FormatMarkdown(const Report& r, bool all) {
  // code spans cannot hold backticks or line breaks
  auto code = [](const std::string& s) { return MarkdownCode(s); };
  std::ostringstream out;
  out << "## " << EscapeMarkdown(VerdictLine(r)) << "\n\n"
      << "adaptbench compare (" << (r.kind == "bench" ? "benchmarks" : "results") << ")\n\n"
      << "- base: " << code(Label(r, true)) << "\n- new: " << code(Label(r, false)) << "\n- alpha "
      << Number(r.options.alpha) << " (" << TestsText(r) << "), min effect "
      << Percent(r.options.min_effect).substr(1) << " (a change of at least it counts)\n- **"
      << Totals(r) << "**\n- " << GeomeanLine(r) << "\n\n";
  const char* unit = r.kind == "bench" ? "reps" : "seeds";
  out << "| " << (r.kind == "bench" ? "benchmark" : "group")
      << " | quantity | verdict | base mean | new mean | change | p | " << unit << " |\n"
      << "|---|---|---|---|---|---|---|---|\n";
  int rows = 0;
  for (const Item& item : r.items) {
    const std::string name = EscapeMarkdown(item.name);
    for (const StatusChange& s : item.status_changes) {
      out << "| " << name << " | status " << EscapeMarkdown(s.what) << " | " << ToString(s.verdict)
          << " | " << EscapeMarkdown(s.base_status) << " | " << EscapeMarkdown(s.new_status)
          << " | | | |\n";
      ++rows;
    }
    for (const Comparison& c : item.comparisons) {
      if (!all && !Listed(c)) continue;
      const std::string ratio = RatioText(c);
      std::string verdict = ToString(c.verdict);
      if (!c.note.empty()) verdict += ": " + c.note;
      out << "| " << name << " | " << EscapeMarkdown(c.quantity) << " | " << EscapeMarkdown(verdict)
          << " | " << Number(c.base_mean) << " | " << Number(c.new_mean) << " | "
          << Percent(c.rel_change) << (ratio.empty() ? "" : " (" + ratio + ")") << " | "
          << (std::isnan(c.p_value) ? std::string("no test") : Fmt("%.3g", c.p_value)) << " | "
          << EscapeMarkdown(SampleText(c, r.kind == "bench" ? "reps" : "seeds")) << " |\n";
      ++rows;
    }
  }
  if (rows == 0) out << "| (no change of at least the minimum effect) | | | | | | | |\n";
  out << "\n";
  std::vector<std::string> missing;
  for (const std::string& s : r.only_base) missing.push_back("missing in new: " + s);
  for (const std::string& s : r.only_new) missing.push_back("missing in base: " + s);
  for (const Item& item : r.items) {
    for (const std::string& s : item.only_base)
      missing.push_back(item.name + ": missing in new: " + s);
    for (const std::string& s : item.only_new)
      missing.push_back(item.name + ": missing in base: " + s);
  }
  for (const auto& [diff, names] : ConfigGroups(r)) {
    std::string list;
    for (std::size_t i = 0; i < names.size(); ++i) list += (i ? ", " : "") + names[i];
    out << "- **different configurations, not compared** (" << names.size()
        << " groups: " << EscapeMarkdown(diff) << "): " << EscapeMarkdown(list) << "\n";
  }
  for (const std::string& s : missing) out << "- " << EscapeMarkdown(s) << "\n";
  for (const Verdict v : {Verdict::kInsufficientData, Verdict::kInconclusive}) {
    for (const auto& [reason, n] : Reasons(r, v)) {
      out << "- " << ToString(v) << ": " << n << " comparisons (" << EscapeMarkdown(reason)
          << ")\n";
    }
  }
  if (r.identical > 0) out << "- identical: " << r.identical << " comparisons\n";
  for (const std::string& s : r.notes) out << "- note: " << EscapeMarkdown(s) << "\n";
  // labels come from sweep files: no control character reaches a terminal or a file
  return TerminalSafeLines(out.str());
}

json ToJson(const Report& r) {
  auto num = [](double x) { return std::isfinite(x) ? json(x) : json(nullptr); };
  json items = json::array();
  for (const Item& item : r.items) {
    json comparisons = json::array();
    for (const Comparison& c : item.comparisons) {
      comparisons.push_back({{"quantity", c.quantity},
                             {"unit", c.unit},
                             {"direction", ToString(c.direction)},
                             {"verdict", ToString(c.verdict)},
                             {"base", c.base},
                             {"new", c.next},
                             {"base_median", num(c.base_median)},
                             {"new_median", num(c.new_median)},
                             {"base_mean", num(c.base_mean)},
                             {"new_mean", num(c.new_mean)},
                             {"base_distinct", c.base_distinct},
                             {"new_distinct", c.new_distinct},
                             {"one_distinct", c.one_distinct},
                             {"rel_change", num(c.rel_change)},
                             {"rel_change_text", Percent(c.rel_change)},
                             {"p_value", num(c.p_value)},
                             {"test", c.test_name},
                             {"paired", c.paired},
                             {"seeds", c.seeds},
                             {"ratio", num(c.ratio)},
                             {"ratio_ci", json::array({num(c.ratio_lo), num(c.ratio_hi)})},
                             {"mann_whitney_p", c.test.p_value},
                             {"beyond_min_effect", c.beyond_min_effect},
                             {"exact", c.test.exact},
                             {"effect", c.test.effect},
                             {"min_p", num(c.min_p)},
                             {"q_value", num(c.q_value)},
                             {"note", c.note}});
    }
    json status = json::array();
    for (const StatusChange& s : item.status_changes) {
      status.push_back({{"what", s.what},
                        {"base", s.base_status},
                        {"new", s.new_status},
                        {"error", s.error},
                        {"verdict", ToString(s.verdict)}});
    }
    items.push_back({{"name", item.name},
                     {"key", item.key},
                     {"base_counts", item.base_counts},
                     {"new_counts", item.new_counts},
                     {"comparisons", comparisons},
                     {"status_changes", status},
                     {"only_base", item.only_base},
                     {"only_new", item.only_new},
                     {"notes", item.notes},
                     {"config_differences", item.config_differences},
                     {"bound", item.bound.empty() ? json() : json(item.bound)}});
  }
  return json{{"verdict", stats::SetVerdictName(r.verdict)},
              {"verdict_note", r.verdict_note},
              {"kind", r.kind},
              {"base", r.base_label},
              {"new", r.new_label},
              {"base_meta", r.base_meta},
              {"new_meta", r.new_meta},
              {"alpha", r.options.alpha},
              {"min_effect", r.options.min_effect},
              {"fdr", r.options.fdr},
              {"fail_on_effect", r.options.fail_on_effect},
              {"items", items},
              {"only_base", r.only_base},
              {"only_new", r.only_new},
              {"notes", r.notes},
              {"counts",
               {{"regressed", r.regressed},
                {"improved", r.improved},
                {"unchanged", r.unchanged},
                {"insufficient_data", r.insufficient},
                {"changed", r.changed},
                {"identical", r.identical},
                {"inconclusive", r.inconclusive}}},
              {"different_config", r.different_config},
              {"geomean", r.geomean},
              {"geomean_n", r.geomean_n}};
}

}  // namespace adb::compare
