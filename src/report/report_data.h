#pragma once

/// @file
/// The report's building blocks shared by its sections (internal to src/report): formatting,
/// the groups of cells (robot, method, load, noise), the sweep's axes in order, a summary
/// group's statistics, table markup and the methods that are bounds rather than learners
/// (results/bounds.h).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <initializer_list>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "report/page.h"
#include "report/results.h"
#include "results/bounds.h"
#include "results/metric_registry.h"

namespace adb::report::internal {

using nlohmann::json;

// ---------------------------------------------------------------------------------------------
// metrics: display names, units, axes and the order of the table columns come from the metric
// registry (results/metric_registry.h)

// the headline metrics: learning curves, heatmaps and noise curves are drawn for these
inline constexpr const char* kCurveMetrics[] = {"nmse", "feedback_ratio", "tracking_error",
                                                "task_space_error"};

using results::MetricLogScale;
using results::MetricRank;
using results::MetricTitle;

inline std::string MetricAxis(const std::string& name) { return results::MetricAxisTitle(name); }

// best is the smallest value unless the registry says higher is better
inline bool LowerIsBetter(const std::string& name) {
  return results::MetricDirection(name) != results::Direction::kHigherBetter;
}

inline void SortMetrics(std::vector<std::string>* names) {
  std::sort(names->begin(), names->end(), [](const std::string& a, const std::string& b) {
    const std::size_t ra = MetricRank(a), rb = MetricRank(b);
    return ra != rb ? ra < rb : a < b;
  });
}

// ---------------------------------------------------------------------------------------------
// formatting

inline std::string Num(double x, const char* fmt = "%.3g") {
  if (!std::isfinite(x)) return std::isnan(x) ? "NaN" : (x > 0 ? "inf" : "-inf");
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, x);
  return buf;
}

// full precision, for data-* attributes that tests and scripts read back
inline std::string Exact(double x) { return Num(x, "%.17g"); }

inline std::string Esc(const std::string& s) { return EscapeHtml(s); }

inline std::optional<double> OptNumber(const json& v) {
  if (v.is_number()) return v.get<double>();
  return std::nullopt;
}

// mean of a number or of the numbers in an array (per joint); nullopt when there are none
inline std::optional<double> JointMean(const json& v) {
  if (v.is_number()) return v.get<double>();
  if (!v.is_array()) return std::nullopt;
  double sum = 0.0;
  int n = 0;
  for (const json& x : v) {
    if (x.is_number()) {
      sum += x.get<double>();
      ++n;
    }
  }
  if (n == 0) return std::nullopt;
  return sum / n;
}

inline std::string Tag(const std::string& status) {
  return "<span class=\"tag " + Esc(status) + "\">" + Esc(status) + "</span>";
}

inline std::string TableOpen(const std::vector<std::string>& heads,
                             const std::string& cls = "sortable") {
  std::string h = "<div class=\"table-wrap\"><table class=\"" + cls + "\"><thead><tr>";
  for (const std::string& c : heads) h += c;
  return h + "</tr></thead><tbody>\n";
}
inline const char* kTableClose = "</tbody></table></div>\n";

inline std::string Th(const std::string& text, bool left = false) {
  return std::string("<th") + (left ? " class=\"l\"" : "") + ">" + Esc(text) + "</th>";
}
inline std::string TdL(const std::string& html) { return "<td class=\"l\">" + html + "</td>"; }
inline std::string TdW(const std::string& html) { return "<td class=\"l wrap\">" + html + "</td>"; }

// ---------------------------------------------------------------------------------------------
// groups of cells: (robot, method, load, noise)

struct GroupKey {
  std::string robot, method, load, noise;
  auto Tie() const { return std::tie(robot, method, load, noise); }
  bool operator<(const GroupKey& o) const { return Tie() < o.Tie(); }
  bool operator==(const GroupKey& o) const { return Tie() == o.Tie(); }
};

inline GroupKey KeyOfCell(const json& cell) {
  const json& l = cell.at("labels");
  return {l.at("robot").get<std::string>(), l.at("method").get<std::string>(),
          l.at("load").get<std::string>(), l.at("noise").get<std::string>()};
}

inline GroupKey KeyOfGroup(const json& g) {
  return {g.at("robot").get<std::string>(), g.at("method").get<std::string>(),
          g.at("load").get<std::string>(), g.at("noise").get<std::string>()};
}

inline bool Finished(const json& cell) { return cell.at("status") != "failed"; }

// the order in which the sweep lists robots, methods, loads and noise levels
struct Axes {
  std::vector<std::string> robots, methods, loads, noises;
  std::map<std::string, double> noise_value;  // noise label -> a number for the x axis

  static void Add(std::vector<std::string>* v, const std::string& s) {
    if (std::find(v->begin(), v->end(), s) == v->end()) v->push_back(s);
  }
  static int Index(const std::vector<std::string>& v, const std::string& s) {
    return static_cast<int>(std::find(v.begin(), v.end(), s) - v.begin());
  }
  bool Less(const GroupKey& a, const GroupKey& b) const {
    auto k = [&](const GroupKey& g) {
      return std::make_tuple(Index(robots, g.robot), Index(loads, g.load), Index(noises, g.noise),
                             Index(methods, g.method));
    };
    return k(a) < k(b);
  }
};

inline Axes AxesOf(const Results& r) {
  Axes a;
  for (const json& c : r.cells) {
    const GroupKey k = KeyOfCell(c);
    Axes::Add(&a.robots, k.robot);
    Axes::Add(&a.methods, k.method);
    Axes::Add(&a.loads, k.load);
    Axes::Add(&a.noises, k.noise);
    // the noise level as a number: its label when numeric, else the joint-angle noise
    char* end = nullptr;
    const double v = std::strtod(k.noise.c_str(), &end);
    if (end != nullptr && *end == '\0' && !k.noise.empty()) {
      a.noise_value[k.noise] = v;
    } else if (c.at("config").at("noise").contains("q") &&
               c.at("config").at("noise").at("q").is_number()) {
      a.noise_value[k.noise] = c.at("config").at("noise").at("q").get<double>();
    }
  }
  for (const json& g : r.summary.at("groups")) {
    const GroupKey k = KeyOfGroup(g);
    Axes::Add(&a.robots, k.robot);
    Axes::Add(&a.methods, k.method);
    Axes::Add(&a.loads, k.load);
    Axes::Add(&a.noises, k.noise);
  }
  std::stable_sort(a.noises.begin(), a.noises.end(),
                   [&](const std::string& x, const std::string& y) {
                     const bool hx = a.noise_value.count(x) != 0, hy = a.noise_value.count(y) != 0;
                     if (hx && hy) return a.noise_value.at(x) < a.noise_value.at(y);
                     return hx && !hy;
                   });
  return a;
}

// summary.json groups by key
inline std::map<GroupKey, const json*> GroupsOf(const Results& r) {
  std::map<GroupKey, const json*> m;
  for (const json& g : r.summary.at("groups")) m[KeyOfGroup(g)] = &g;
  return m;
}

// a metric's mean and confidence interval from a summary group; nullopt when absent or null
struct Stat {
  double mean = 0.0, lo = 0.0, hi = 0.0;
  int n = 0;
  bool has_ci = false;
  std::string ci_method;  // "" in a summary written before intervals named their method
  std::string ci_of;      // what the interval is of: "mean", "geometric_mean", ...
};
inline std::optional<Stat> StatOf(const json* group, const std::string& metric) {
  if (group == nullptr || !group->at("metrics").contains(metric)) return std::nullopt;
  const json& m = group->at("metrics").at(metric);
  if (!m.at("mean").is_number()) return std::nullopt;
  Stat s;
  s.mean = m.at("mean").get<double>();
  s.n = m.at("n").get<int>();
  if (m.contains("ci95") && m.at("ci95").is_array() && m.at("ci95")[0].is_number() &&
      m.at("ci95")[1].is_number()) {
    s.lo = m.at("ci95")[0].get<double>();
    s.hi = m.at("ci95")[1].get<double>();
    s.has_ci = true;
    if (m.contains("ci_method") && m.at("ci_method").is_string())
      s.ci_method = m.at("ci_method").get<std::string>();
    if (m.contains("ci_of") && m.at("ci_of").is_string())
      s.ci_of = m.at("ci_of").get<std::string>();
  } else {
    s.lo = s.hi = s.mean;
  }
  return s;
}

// the 95 % interval as the page shows it, "" without one (identical seeds, too few): "± half"
// for a symmetric interval of the mean (Student t), "[lo, hi]" for one that is not (on the log
// or logit scale, cut to the metric's domain, a bootstrap)
inline std::string CiText(const Stat& s) {
  if (!s.has_ci || s.n <= 1) return "";
  if (s.ci_method.empty() || s.ci_method == "student_t")
    return "\u00b1 " + Num((s.hi - s.lo) / 2, "%.2g");
  return "[" + Num(s.lo, "%.2g") + ", " + Num(s.hi, "%.2g") + "]";
}

// CiText in a span that names the interval's method and what it is of
inline std::string CiSpan(const Stat& s, const std::string& before = " ") {
  const std::string t = CiText(s);
  if (t.empty()) return "";
  std::string of = s.ci_of.empty() ? "mean" : s.ci_of;
  std::replace(of.begin(), of.end(), '_', ' ');  // "geometric mean"
  return before + "<span class=\"ci\" title=\"95 % interval of the " + Esc(of) +
         (s.ci_method.empty() ? std::string() : " (" + Esc(s.ci_method) + ")") + "\">" + t +
         "</span>";
}

inline std::string StatHtml(const Stat& s) {
  std::string h = Num(s.mean) + CiSpan(s);
  h += " <span class=\"n\">n=" + std::to_string(s.n) + "</span>";
  return h;
}

// The recovery of a group's switches (summary metrics adaptation_recovered: k of n (seed,
// switch) pairs, adaptation_censored_at: T of "> T s"); nullopt when the group has no scored
// switch. A group is censored when k < n: its adaptation time (the mean over the k recovered
// pairs, none when k is 0) is shown as censored and never as a best value.
struct Recovery {
  int k = 0, n = 0;
  std::optional<double> censored_at;  // [s]
  bool censored() const { return k < n; }
};
inline std::optional<Recovery> RecoveryOf(const json* group) {
  if (group == nullptr || !group->at("metrics").contains("adaptation_recovered")) {
    return std::nullopt;
  }
  const json& m = group->at("metrics").at("adaptation_recovered");
  if (!m.at("mean").is_number() || !m.at("n").is_number_integer()) return std::nullopt;
  Recovery r;
  r.n = m.at("n").get<int>();
  r.k = static_cast<int>(std::lround(m.at("mean").get<double>() * r.n));
  if (group->at("metrics").contains("adaptation_censored_at")) {
    const json& c = group->at("metrics").at("adaptation_censored_at");
    if (c.at("mean").is_number()) r.censored_at = c.at("mean").get<double>();
  }
  return r;
}

// "k of n recovered"
inline std::string RecoveredText(const Recovery& r) {
  return std::to_string(r.k) + " of " + std::to_string(r.n) + " recovered";
}

// A censored adaptation time as text: "> T s (k of n recovered)" when none recovered, else the
// mean over the recovered "x s (k of n recovered, the rest > T s)"; `mean` is the group's
// adaptation_time.
inline std::string CensoredAdaptationText(const Recovery& r, std::optional<double> mean) {
  if (r.k == 0 || !mean) {
    return "> " + (r.censored_at ? Num(*r.censored_at) : std::string("T")) + " s (" +
           RecoveredText(r) + ")";
  }
  return Num(*mean) + " s (" + RecoveredText(r) +
         (r.censored_at ? ", the rest > " + Num(*r.censored_at) + " s" : std::string()) + ")";
}

// metrics with at least one mean in the groups of `robot`
inline std::vector<std::string> MetricsOfRobot(const Results& r, const std::string& robot) {
  std::set<std::string> names;
  for (const json& g : r.summary.at("groups")) {
    if (g.at("robot") != robot) continue;
    for (const auto& [name, m] : g.at("metrics").items()) {
      if (m.is_object() && m.contains("mean") && m.at("mean").is_number()) names.insert(name);
    }
    // a group whose every switch is censored has no mean adaptation time, but shows "> T s"
    if (RecoveryOf(&g)) names.insert("adaptation_time");
  }
  // shown inside the adaptation time ("> T s"), not as a column of its own
  names.erase("adaptation_censored_at");
  std::vector<std::string> v(names.begin(), names.end());
  SortMetrics(&v);
  return v;
}

// ---------------------------------------------------------------------------------------------
// links and bounds

/// An HTML id from `prefix` and a hash of `parts` (FNV-1a, stable across runs and builds):
/// labels may hold any character, ids may not.
inline std::string Anchor(const std::string& prefix, std::initializer_list<std::string> parts) {
  std::uint64_t h = 1469598103934665603ull;
  for (const std::string& p : parts) {
    for (const unsigned char c : p) h = (h ^ c) * 1099511628211ull;
    h = (h ^ 0x1fu) * 1099511628211ull;  // a separator: ("ab", "c") differs from ("a", "bc")
  }
  char buf[24];
  std::snprintf(buf, sizeof buf, "%012llx", static_cast<unsigned long long>(h & 0xffffffffffffull));
  return prefix + "-" + buf;
}

/// What every section reads: the results, the sweep's axes, the summary groups, the cells of
/// each group and how the page links to a cell's file.
struct ReportData {
  const Results& r;
  const Results* base;
  Axes axes;
  std::map<GroupKey, const json*> groups;
  std::map<GroupKey, std::vector<const json*>> cells;  // the cells of a group, in seed order
  std::map<std::string, std::string> method_name;      // method label -> the method's name
  std::map<std::string, results::MethodBound> bounds;  // method label -> its bound, if any
  std::string cells_href;                              // a cell file's link is this + id + ".json"

  ReportData(const Results& results, const Results* baseline, std::string href)
      : r(results),
        base(baseline),
        axes(AxesOf(results)),
        groups(GroupsOf(results)),
        bounds(results::MethodBounds(results.cells)),
        cells_href(std::move(href)) {
    for (const json& c : results.cells) {
      cells[KeyOfCell(c)].push_back(&c);
      const json& m = c.at("config").at("method");
      if (m.contains("name") && m.at("name").is_string())
        method_name[c.at("labels").at("method").get<std::string>()] =
            m.at("name").get<std::string>();
    }
    for (auto& [k, v] : cells) {
      std::stable_sort(v.begin(), v.end(), [](const json* a, const json* b) {
        return a->at("seed").get<std::uint64_t>() < b->at("seed").get<std::uint64_t>();
      });
    }
  }

  /// The bound a method label is (results/bounds.h, decided from its cells: privileged or
  /// feedback only); a label without cells falls back on its name. Bounds are shown apart,
  /// labelled with their kind, and never ranked, starred or called the best learned method.
  results::MethodBound Bound(const std::string& method_label) const {
    const auto b = bounds.find(method_label);
    if (b != bounds.end()) return b->second;
    const auto it = method_name.find(method_label);
    return results::BoundByName(it == method_name.end() ? method_label : it->second);
  }
  bool IsBound(const std::string& method_label) const { return Bound(method_label).is_bound(); }
  /// The method's name (config.method.name), else the label itself.
  const std::string& NameOf(const std::string& method_label) const {
    const auto it = method_name.find(method_label);
    return it == method_name.end() ? method_label : it->second;
  }
  /// ` data-bound="<kind id>" data-bound-label="<label>"` for a bound's table row, else "".
  std::string BoundAttrs(const std::string& method_label) const {
    const results::MethodBound b = Bound(method_label);
    if (!b.is_bound()) return "";
    return std::string(" data-bound=\"") + b.Id() + "\" data-bound-label=\"" + Esc(b.Label()) +
           "\"";
  }
  /// The tag beside a bound's name: "bound" with its kind ("feedback only", "privileged: true
  /// dynamics and payloads"); "" for a learned method.
  std::string BoundTag(const std::string& method_label) const {
    const results::MethodBound b = Bound(method_label);
    if (!b.is_bound()) return "";
    return " <span class=\"bound-tag\" title=\"" + Esc(b.Label()) + "\">bound: " +
           Esc(b.kind == results::BoundKind::kFeedbackOnly ? "feedback only" : "privileged") +
           "</span>";
  }

  /// Links to the cell files of a group: one per seed, titled by seed and status.
  std::string CellLinks(const GroupKey& k) const {
    const auto it = cells.find(k);
    if (it == cells.end()) return "";
    std::string h;
    for (const json* c : it->second) {
      const std::string id = c->at("id").get<std::string>();
      const std::string seed = std::to_string(c->at("seed").get<std::uint64_t>());
      const std::string status = c->at("status").get<std::string>();
      h += std::string(h.empty() ? "" : " ") + "<a class=\"cell-link" +
           (status == "ok" ? "" : " " + Esc(status)) + "\" href=\"" + Esc(cells_href + id) +
           ".json\" title=\"seed " + seed + " (" + Esc(status) + "): cells/" + Esc(id) +
           ".json\">s" + seed + "</a>";
    }
    return h;
  }
};

/// The headline metric of a robot: the task-space error where measured, else the joint-space
/// tracking error; "" when neither is.
inline std::string HeadlineMetric(const ReportData& d, const std::string& robot) {
  const std::vector<std::string> m = MetricsOfRobot(d.r, robot);
  for (const char* name : {"task_space_error", "tracking_error"}) {
    if (std::find(m.begin(), m.end(), name) != m.end()) return name;
  }
  return "";
}

/// Method labels shortened for legends and panel headers: of the `key=value` parameters in
/// "name[key=value,...]", those every label of the same name shares are dropped (tooltips and
/// tables keep the full label). A label that is not of that form stays as it is.
inline std::map<std::string, std::string> ShortMethodLabels(
    const std::vector<std::string>& labels) {
  struct Parsed {
    std::string name;
    std::vector<std::string> params;
    bool ok = false;
  };
  auto parse = [](const std::string& l) {
    Parsed p;
    const std::size_t open = l.find('[');
    if (open == std::string::npos || l.back() != ']') return p;
    p.name = l.substr(0, open);
    int depth = 0;
    std::string cur;
    for (std::size_t i = open + 1; i + 1 < l.size(); ++i) {
      const char c = l[i];
      if (c == '[' || c == '{') ++depth;
      if (c == ']' || c == '}') --depth;
      if (c == ',' && depth == 0) {
        p.params.push_back(cur);
        cur.clear();
      } else {
        cur += c;
      }
    }
    if (!cur.empty()) p.params.push_back(cur);
    p.ok = depth == 0;
    return p;
  };
  std::map<std::string, std::vector<Parsed>> by_name;
  std::map<std::string, Parsed> parsed;
  for (const std::string& l : labels) {
    parsed[l] = parse(l);
    if (parsed[l].ok) by_name[parsed[l].name].push_back(parsed[l]);
  }
  std::map<std::string, std::string> out;
  for (const std::string& l : labels) {
    const Parsed& p = parsed[l];
    if (!p.ok || by_name[p.name].size() < 2) {
      out[l] = l;
      continue;
    }
    std::string kept;
    for (const std::string& kv : p.params) {
      bool shared = true;
      for (const Parsed& o : by_name[p.name])
        shared = shared && std::find(o.params.begin(), o.params.end(), kv) != o.params.end();
      if (shared) continue;
      if (!kept.empty()) kept += ',';
      kept += kv;
    }
    out[l] = kept.empty() ? l : p.name + "[" + kept + "]";
  }
  return out;
}

/// A vega expression that maps a full method label (datum.label, or `field`) to its short one.
inline std::string ShortLabelExpr(const std::vector<std::string>& labels,
                                  const std::string& field = "datum.label") {
  json m = json::object();
  for (const auto& [full, brief] : ShortMethodLabels(labels)) {
    if (full != brief) m[full] = brief;
  }
  if (m.empty()) return field;
  return m.dump() + "[" + field + "] || " + field;
}

/// A colour encoding by method in the sweep's order, its legend below the chart with the
/// short labels (full labels in tooltips).
// the colour scale of the methods: more than ten take the 20-colour scheme, so that no two share
// a colour
inline json MethodScale(const std::vector<std::string>& methods) {
  json scale = {{"domain", methods}};
  if (methods.size() > 10) scale["scheme"] = "tableau20";
  return scale;
}

inline json MethodColorBelow(const std::vector<std::string>& methods, int columns = 3) {
  return {{"field", "method"},
          {"type", "nominal"},
          {"scale", MethodScale(methods)},
          {"legend",
           {{"orient", "bottom"},
            {"columns", columns},
            {"labelLimit", 300},
            {"labelExpr", ShortLabelExpr(methods)}}}};
}

/// The two layers of a seed-band chart: the band from field "min" to "max" under `line`, both
/// coloured by `color`.
inline json BandLayers(const json& x, const json& y, const json& band_y, const json& color,
                       const json& tip, double opacity, json line) {
  line["tooltip"] = true;
  // the merged legend would take the band's opacity: its symbols are drawn opaque
  json c = color;
  if (c.contains("legend") && c["legend"].is_object()) c["legend"]["symbolOpacity"] = 1;
  return json::array(
      {{{"mark", {{"type", "area"}, {"opacity", opacity}, {"tooltip", true}}},
        {"encoding",
         {{"x", x}, {"y", band_y}, {"y2", {{"field", "max"}}}, {"color", c}, {"tooltip", tip}}}},
       {{"mark", std::move(line)},
        {"encoding", {{"x", x}, {"y", y}, {"color", c}, {"tooltip", tip}}}}});
}

// A log axis spans at most this many decades below its largest value ("floor 1e-07" in its title):
// an exact zero or a 1e-29 (the oracle's nMSE without noise) would otherwise stretch it and squash
// every other line. Smaller values are drawn at the floor, which the axis title states; tooltips
// keep them.
inline constexpr int kLogDecades = 6;

// the floor of a log axis over `fields` of `values`, if any value lies below it
inline std::optional<double> LogFloor(const json& values,
                                      std::initializer_list<const char*> fields) {
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  for (const json& v : values) {
    for (const char* f : fields) {
      if (!v.contains(f) || !v.at(f).is_number()) continue;
      const double x = v.at(f).get<double>();
      if (!std::isfinite(x)) continue;
      hi = std::max(hi, x);
      if (x > 0) lo = std::min(lo, x);
    }
  }
  if (!(hi > 0)) return std::nullopt;
  const double floor = std::pow(10.0, std::floor(std::log10(hi)) - kLogDecades);
  bool below = false;
  for (const json& v : values) {
    for (const char* f : fields) {
      if (v.contains(f) && v.at(f).is_number() && v.at(f).get<double>() < floor) below = true;
    }
  }
  if (!below && lo >= floor) return std::nullopt;
  return floor;
}

// a log scale over `fields` of `values` stopping at their LogFloor, which is then appended to
// the axis `title` ("… (floor 1e-07)")
inline json LogScale(const json& values, std::initializer_list<const char*> fields,
                     std::string* title) {
  json scale = {{"type", "log"}};
  if (const auto floor = LogFloor(values, fields)) {
    scale["domainMin"] = *floor;
    scale["clamp"] = true;
    *title += " (floor " + Num(*floor, "%.0e") + ")";
  }
  return scale;
}

/// The sections written in their own files.
std::string HeadlineHtml(const ReportData& d, int regressions, int improvements);
std::string PaperFiguresHtml(const ReportData& d, const json& figures, std::string* markdown);
/// "Methods compared" (methods_compared.cc), when the cells record their methods' costs.
bool HasMethodCosts(const Results& r);
/// With `markdown`, the ranked tables are appended to it as Markdown (methods_compared.md).
std::string MethodsComparedHtml(const ReportData& d, Page* page, std::string* markdown = nullptr);
/// summary.csv (one row per group and metric) and cells.csv (one row per cell, its scalars).
std::string SummaryCsv(const Results& r);
std::string CellsCsv(const Results& r);

}  // namespace adb::report::internal
