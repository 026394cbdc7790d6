// "Methods compared": every method of the results on the same robots, loads and noise, ranked
// per robot and load, with what each needs (the cells' costs: labeled data, models,
// parameters, CPU time per control step, total and the method's own share) beside what it
// achieves; the bounds (results/bounds.h) listed apart, never ranked; the CPU per step per
// noise level; across loads, the interquartile mean of a normalised score with a stratified
// bootstrap interval and the probability of improvement between the learned methods
// (stats/aggregate.h); accuracy against labeled data and against compute with the learned
// methods' Pareto front; noise robustness; the tracking error around a sudden switch for every
// method on one chart.

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "common/rng.h"
#include "common/terminal.h"
#include "report/report_data.h"
#include "stats/aggregate.h"

namespace adb::report::internal {
namespace {

// a group's costs (robot, method, load, noise): means over its finished cells
struct Costs {
  double labeled_s = 0.0, unlabeled_s = 0.0, conditions = 0.0, models = 0.0, parameters = 0.0;
  double training_cpu_s = 0.0, test_us_per_step = 0.0;
  bool privileged = false, online = false;
  int cells = 0;
};

double Number(const json& j, std::initializer_list<const char*> path) {
  const json* p = &j;
  for (const char* k : path) {
    if (!p->is_object() || !p->contains(k)) return 0.0;
    p = &p->at(k);
  }
  return p->is_number() ? p->get<double>() : 0.0;
}

std::map<GroupKey, Costs> CostsOf(const Results& r) {
  std::map<GroupKey, Costs> out;
  for (const json& c : r.cells) {
    if (c.at("status") == "failed" || !c.contains("costs") || !c.at("costs").is_object()) continue;
    const json& k = c.at("costs");
    Costs& s = out[KeyOfCell(c)];
    s.labeled_s += Number(k, {"labeled_data", "seconds"});
    s.unlabeled_s += Number(k, {"unlabeled_data", "seconds"});
    s.conditions += Number(k, {"labeled_data", "conditions"});
    s.models += Number(k, {"models"});
    s.parameters += Number(k, {"parameters"});
    s.training_cpu_s += Number(k, {"cpu", "training_s"});
    s.test_us_per_step += Number(k, {"cpu", "test_per_step_us"});
    s.privileged = s.privileged || k.value("privileged", false);
    s.online = s.online || k.value("online", false);
    ++s.cells;
  }
  for (auto& [key, s] : out) {
    const double n = s.cells;
    for (double* x : {&s.labeled_s, &s.unlabeled_s, &s.conditions, &s.models, &s.parameters,
                      &s.training_cpu_s, &s.test_us_per_step})
      *x /= n;
  }
  return out;
}

// (robot, method, load) -> the reason the method does not apply (summary.json not_applicable)
std::map<std::tuple<std::string, std::string, std::string>, std::string> NotApplicable(
    const Results& r) {
  std::map<std::tuple<std::string, std::string, std::string>, std::string> out;
  const json& na = r.summary.value("not_applicable", json::array());
  for (const json& g : na) {
    if (!g.is_object()) continue;
    const json& l = g.contains("labels") ? g.at("labels") : g;
    if (!l.contains("robot") || !l.contains("method") || !l.contains("load")) continue;
    out[{l.at("robot").get<std::string>(), l.at("method").get<std::string>(),
         l.at("load").get<std::string>()}] = g.value("reason", std::string());
  }
  return out;
}

// the first estimate-error metric a group has: what the method estimates, scored
std::optional<std::pair<std::string, Stat>> EstimateError(const json* group) {
  for (const char* m : {"mass_nmse", "load_nmse", "context_accuracy"}) {
    if (const auto s = StatOf(group, m)) return std::make_pair(std::string(m), *s);
  }
  return std::nullopt;
}

// a metric's mean and its interval (CiText; none for identical seeds); the metric and the exact
// mean as data (checked against summary.json by the tests)
std::string Cell(const std::optional<Stat>& s, const std::string& metric) {
  if (!s) return "<td class=\"na\">\u2013</td>";
  return "<td data-metric=\"" + Esc(metric) + "\" data-mean=\"" + Exact(s->mean) + "\">" +
         Num(s->mean) + CiSpan(*s, "<br>") + "</td>";
}

// the adaptation time with its recovered count: "x (k of n recovered)", marked censored and
// "> T s" when some (seed, switch) never recovered
std::string AdaptText(const std::optional<Stat>& s, const std::optional<Recovery>& rec) {
  if (rec && rec->censored()) {
    return CensoredAdaptationText(*rec, s ? std::optional<double>(s->mean) : std::nullopt);
  }
  if (!s) return "\u2013";
  const std::string ci = CiText(*s);
  return Num(s->mean) + (ci.empty() ? std::string() : " " + ci) +
         (rec ? " (" + RecoveredText(*rec) + ")" : std::string());
}

std::string AdaptCell(const std::optional<Stat>& s, const std::optional<Recovery>& rec) {
  if (!rec || !rec->censored()) {
    std::string c = Cell(s, "adaptation_time");
    if (rec && s) {
      c.insert(c.size() - 5, "<br><span class=\"n\">" + Esc(RecoveredText(*rec)) + "</span>");
    }
    return c;
  }
  return "<td class=\"censored\" data-metric=\"adaptation_time\" data-censored=\"" +
         std::to_string(rec->k) + " of " + std::to_string(rec->n) + "\"" +
         (s ? " data-mean=\"" + Exact(s->mean) + "\"" : std::string()) +
         "><span class=\"censored-tag\">censored</span> " + Esc(AdaptText(s, rec)) + "</td>";
}

// the CPU per control step [us] of a method and its own share: the total less the simulation's
// and sensors' share, which is the feedback-only bound's (pd's) under the same robot, load and
// noise; `own` is nullopt without that bound, and `is_sim` marks the bound's own row
struct Cpu {
  double total = 0.0;
  std::optional<double> own;
  bool is_sim = false;
};

std::string CpuTd(const Cpu& c) {
  std::string h = "<td data-us-per-step=\"" + Exact(c.total) + "\"";
  if (c.own) h += " data-own-us-per-step=\"" + Exact(*c.own) + "\"";
  h += ">" + Num(c.total, "%.3g");
  if (c.is_sim) {
    h += "<br><span class=\"n\">the simulation</span>";
  } else if (c.own) {
    h += "<br><span class=\"n\">own " + Num(*c.own, "%.2g") + "</span>";
  }
  return h + "</td>";
}

std::string MdCpu(const Cpu& c) {
  if (c.is_sim) return Num(c.total, "%.3g") + " (the simulation)";
  return Num(c.total, "%.3g") + (c.own ? " (own " + Num(*c.own, "%.2g") + ")" : std::string());
}

std::string CostCells(const Costs* c, const Cpu& cpu) {
  if (c == nullptr) return "<td class=\"na\" colspan=\"4\">no costs recorded</td>";
  std::string data = Num(c->labeled_s, "%.3g") + " s";
  if (c->conditions > 0)
    data += " <span class=\"n\">" + Num(c->conditions, "%.0f") + " cond.</span>";
  if (c->unlabeled_s > 0) data += "<br>+ " + Num(c->unlabeled_s, "%.3g") + " s unlabeled";
  if (c->online) data += "<br><span class=\"n\">learns online</span>";
  return "<td data-labeled-s=\"" + Exact(c->labeled_s) + "\">" + data + "</td><td>" +
         Num(c->models, "%.3g") + "</td><td>" + Num(c->parameters, "%.3g") + "</td>" + CpuTd(cpu);
}

// the feedback-only bound of the sweep (pd), the first in the sweep's order; "" when none
std::string FeedbackBound(const ReportData& d) {
  for (const std::string& m : d.axes.methods) {
    if (d.Bound(m).kind == results::BoundKind::kFeedbackOnly) return m;
  }
  return "";
}

// a group's CPU per step with its own share beside the feedback-only bound's
Cpu CpuOf(const ReportData& d, const std::map<GroupKey, Costs>& costs, const GroupKey& k) {
  Cpu c;
  const auto it = costs.find(k);
  if (it == costs.end()) return c;
  c.total = it->second.test_us_per_step;
  const std::string sim = FeedbackBound(d);
  if (sim.empty()) return c;
  if (sim == k.method) {
    c.is_sim = true;
    c.own = 0.0;
    return c;
  }
  const auto s = costs.find({k.robot, sim, k.load, k.noise});
  if (s != costs.end()) c.own = c.total - s->second.test_us_per_step;
  return c;
}

// per robot: the CPU per control step per method and noise level, the mean over the robot's
// loads (and their seeds) with the method's own share
std::string CpuTable(const ReportData& d, const std::map<GroupKey, Costs>& costs,
                     const std::string& robot, std::string* md) {
  std::vector<std::string> heads = {Th("method", true)};
  std::string md_head = "| method |", md_rule = "|:-|";
  for (const std::string& noise : d.axes.noises) {
    heads.push_back(Th("noise " + noise));
    md_head += " noise " + EscapeMarkdown(noise) + " |";
    md_rule += "-:|";
  }
  std::string rows, md_rows;
  for (const std::string& method : d.axes.methods) {
    std::string row, md_row;
    bool any = false;
    for (const std::string& noise : d.axes.noises) {
      double total = 0.0, own = 0.0;
      int n = 0, n_own = 0;
      bool is_sim = false;
      for (const std::string& load : d.axes.loads) {
        const GroupKey k{robot, method, load, noise};
        if (costs.count(k) == 0) continue;
        const Cpu c = CpuOf(d, costs, k);
        total += c.total;
        ++n;
        is_sim = c.is_sim;
        if (c.own) {
          own += *c.own;
          ++n_own;
        }
      }
      if (n == 0) {
        row += "<td class=\"na\">\u2013</td>";
        md_row += " \u2013 |";
        continue;
      }
      any = true;
      Cpu mean{total / n, n_own > 0 ? std::optional<double>(own / n_own) : std::nullopt, is_sim};
      std::string td = CpuTd(mean);
      row += td.insert(3, " data-noise=\"" + Esc(noise) + "\"");
      md_row += ' ';
      md_row += MdCpu(mean);
      md_row += " |";
    }
    if (!any) continue;
    rows += "<tr data-robot=\"" + Esc(robot) + "\" data-method=\"" + Esc(method) + "\"" +
            d.BoundAttrs(method) + ">" + TdW(Esc(method) + d.BoundTag(method)) + row + "</tr>\n";
    md_rows += "| " + EscapeMarkdown(method) + " |" + md_row + "\n";
  }
  if (rows.empty()) return "";
  const std::string sim = FeedbackBound(d);
  const std::string caption =
      "CPU time per control step of the test episode [\u00b5s], per noise level: the mean over "
      "the robot's loads and their seeds (each load's noise level has its own cost: sensor noise "
      "changes how much a learner updates). Below it the method's own share: the total less " +
      (sim.empty() ? std::string("the feedback-only bound's (none in these results)")
                   : "<code>" + Esc(sim) +
                         "</code>'s under the same load and noise, which is the simulation's "
                         "and sensors'") +
      "; a difference of two means, so a light method's share is within the timing noise.";
  if (md != nullptr) {
    *md += "CPU per control step [\u00b5s] of " + EscapeMarkdown(robot) +
           " per noise level (mean over its loads and seeds; own: less " +
           (sim.empty() ? std::string("nothing") : "`" + sim + "`") +
           "'s under the same load and noise)\n\n" + md_head + "\n" + md_rule + "\n" + md_rows +
           "\n";
  }
  return "<h4>" + Esc(robot) + ": CPU per control step by noise level</h4>\n<p class=\"note\">" +
         caption + "</p>\n" + TableOpen(heads, "compared-cpu") + rows + kTableClose;
}

// the headline metric of a group's finished cells, one value per seed
std::vector<double> SeedValues(const ReportData& d, const GroupKey& k, const std::string& metric) {
  std::vector<double> v;
  const auto it = d.cells.find(k);
  if (it == d.cells.end()) return v;
  for (const json* c : it->second) {
    if (c->at("status") != "ok") continue;
    const json& s = c->at("metrics").value("summary", json::object());
    if (s.is_object() && s.contains(metric) && s.at(metric).is_number()) {
      const double x = s.at(metric).get<double>();
      if (std::isfinite(x)) v.push_back(x);
    }
  }
  return v;
}

// "0.42 [0.31, 0.55]" with the exact numbers as data
std::string EstimateHtml(const stats::AggregateEstimate& e, const char* fmt = "%.3g") {
  return Num(e.value, fmt) + "<br><span class=\"ci\">[" + Num(e.lo, fmt) + ", " + Num(e.hi, fmt) +
         "]</span>";
}
std::string EstimateMd(const stats::AggregateEstimate& e, const char* fmt = "%.3g") {
  return Num(e.value, fmt) + " [" + Num(e.lo, fmt) + ", " + Num(e.hi, fmt) + "]";
}

// Per noise level, across the robot's loads: the learned methods' interquartile mean of the
// normalised score (the headline metric over the feedback-only bound's mean on the same load and
// noise) over every (load, seed) run, with a stratified bootstrap interval, and the probability
// of improvement between each pair; the bounds are left out.
std::string AggregatesHtml(const ReportData& d, const std::string& robot, const std::string& metric,
                           std::string* md) {
  if (!LowerIsBetter(metric)) return "";
  const std::string sim = FeedbackBound(d);
  if (sim.empty()) {
    return "<p class=\"note\">No feedback-only bound (<code>pd</code>) in these results: no "
           "normalised score, so no aggregate across loads.</p>";
  }
  std::string h;
  for (const std::string& noise : d.axes.noises) {
    struct Entry {
      std::string method;
      stats::Strata runs;
      int finished = 0, cells = 0, loads = 0;
      stats::AggregateEstimate iqm;
    };
    std::vector<Entry> entries;
    std::vector<std::string> skipped_loads;
    for (const std::string& method : d.axes.methods) {
      if (d.IsBound(method)) continue;
      Entry e{method, stats::Strata(d.axes.loads.size()), 0, 0, 0, {}};
      for (std::size_t l = 0; l < d.axes.loads.size(); ++l) {
        const std::string& load = d.axes.loads[l];
        const auto cells = d.cells.find({robot, method, load, noise});
        if (cells == d.cells.end()) continue;
        const auto norm = StatOf(d.groups.count({robot, sim, load, noise})
                                     ? d.groups.at({robot, sim, load, noise})
                                     : nullptr,
                                 metric);
        if (!norm || !(norm->mean > 0) || !std::isfinite(norm->mean)) {
          if (std::find(skipped_loads.begin(), skipped_loads.end(), load) == skipped_loads.end())
            skipped_loads.push_back(load);
          continue;
        }
        e.cells += static_cast<int>(cells->second.size());
        for (const double x : SeedValues(d, {robot, method, load, noise}, metric))
          e.runs[l].push_back(x / norm->mean);
        e.finished += static_cast<int>(e.runs[l].size());
        e.loads += e.runs[l].empty() ? 0 : 1;
      }
      if (e.finished == 0) continue;
      e.iqm = stats::IqmWithInterval(
          e.runs, stats::kAggregateResamples,
          DeriveSeed(stats::kAggregateSeed, robot + "\n" + noise + "\n" + method));
      entries.push_back(std::move(e));
    }
    if (entries.empty()) continue;
    std::stable_sort(entries.begin(), entries.end(),
                     [](const Entry& a, const Entry& b) { return a.iqm.value < b.iqm.value; });
    std::vector<std::string> heads = {Th("method", true), Th("IQM of the score [95 % CI]"),
                                      Th("runs (loads)")};
    std::string md_head = "| method | IQM of the score [95 % CI] | runs (loads) |";
    std::string md_rule = "|:-|-:|-:|";
    if (entries.size() > 1) {
      for (const Entry& e : entries) {
        heads.push_back(Th("P(\u00b7 < " + e.method + ")"));
        md_head += " P(\u00b7 < " + EscapeMarkdown(e.method) + ") |";
        md_rule += "-:|";
      }
    }
    std::string rows, md_rows;
    for (const Entry& a : entries) {
      std::string row = "<tr data-robot=\"" + Esc(robot) + "\" data-noise=\"" + Esc(noise) +
                        "\" data-method=\"" + Esc(a.method) + "\"><td class=\"l wrap\">" +
                        Esc(a.method) + "</td><td data-iqm=\"" + Exact(a.iqm.value) +
                        "\" data-lo=\"" + Exact(a.iqm.lo) + "\" data-hi=\"" + Exact(a.iqm.hi) +
                        "\">" + EstimateHtml(a.iqm) + "</td><td>" + std::to_string(a.finished) +
                        (a.finished < a.cells ? " of " + std::to_string(a.cells) : std::string()) +
                        " (" + std::to_string(a.loads) + ")</td>";
      std::string md_row =
          "| " + EscapeMarkdown(a.method) + " | " + EstimateMd(a.iqm) + " | " +
          std::to_string(a.finished) +
          (a.finished < a.cells ? " of " + std::to_string(a.cells) : std::string()) + " (" +
          std::to_string(a.loads) + ") |";
      if (entries.size() > 1) {
        for (const Entry& b : entries) {
          if (&a == &b) {
            row += "<td class=\"na\">\u2013</td>";
            md_row += " \u2013 |";
            continue;
          }
          const stats::AggregateEstimate p = stats::ProbabilityOfImprovementWithInterval(
              a.runs, b.runs, stats::kAggregateResamples,
              DeriveSeed(stats::kAggregateSeed,
                         robot + "\n" + noise + "\n" + a.method + "\n" + b.method));
          if (!std::isfinite(p.value)) {
            row += "<td class=\"na\">\u2013</td>";
            md_row += " \u2013 |";
            continue;
          }
          row += "<td data-vs=\"" + Esc(b.method) + "\" data-p=\"" + Exact(p.value) + "\">" +
                 EstimateHtml(p, "%.2f") + "</td>";
          md_row += " " + EstimateMd(p, "%.2f") + " |";
        }
      }
      rows += row + "</tr>\n";
      md_rows += md_row + "\n";
    }
    const std::string what =
        "Across loads, noise " + Esc(noise) + ": each learned method's score is its " +
        Esc(MetricTitle(metric)) +
        " on one (load, seed) run divided by the mean of the "
        "feedback-only bound <code>" +
        Esc(sim) +
        "</code> on that load and noise (1: no better "
        "than feedback alone; 0: no error), so that loads are comparable. IQM: the interquartile "
        "mean of the scores of all its runs (the mean of the middle half), with a 95 % "
        "stratified bootstrap interval (" +
        std::to_string(stats::kAggregateResamples) +
        " resamples of the seeds within each load). P(\u00b7 < B): the probability that a run of "
        "the row's method scores below (better than) a run of B on the same load, averaged over "
        "the loads, with its bootstrap interval (Agarwal et al. 2021, \u201cDeep RL at the edge "
        "of the statistical precipice\u201d). Rows by IQM; bounds are left out; runs that "
        "diverged or failed are not scores (\u201ck of n\u201d)." +
        (skipped_loads.empty() ? std::string()
                               : " Left out, without a positive mean of the bound: " +
                                     [&] {
                                       std::string l;
                                       for (const std::string& x : skipped_loads)
                                         l += (l.empty() ? "" : ", ") + Esc(x);
                                       return l;
                                     }() +
                                     ".");
    h += "<h4>" + Esc(robot) + ": across loads, noise " + Esc(noise) + "</h4>\n<p class=\"note\">" +
         what + "</p>\n" + TableOpen(heads, "aggregate") + rows + kTableClose;
    if (md != nullptr) {
      *md += "Across loads, " + EscapeMarkdown(robot) + ", noise " + EscapeMarkdown(noise) +
             ": IQM of " + EscapeMarkdown(MetricTitle(metric)) + " over `" + EscapeMarkdown(sim) +
             "`'s mean per load (stratified bootstrap 95 % CI); P(\u00b7 < B) averaged over "
             "loads\n\n" +
             md_head + "\n" + md_rule + "\n" + md_rows + "\n";
    }
  }
  return h;
}

// per robot: the headline metric against the noise level per method and load; the windowed
// tracking error around a sudden switch (loads with one switch), every method on one chart
// with its seeds' band
std::string NoiseAndSwitchCharts(const ReportData& d, Page* page) {
  std::string h;
  const json color = MethodColorBelow(d.axes.methods);
  // the bounds' lines are dashed: drawn apart from the learned methods'
  const json dash = {{"field", "kind"},
                     {"type", "nominal"},
                     {"scale", {{"domain", {"learned", "bound"}}, {"range", {{1, 0}, {4, 3}}}}},
                     {"legend", {{"title", nullptr}, {"orient", "bottom"}}}};
  auto kind = [&](const std::string& method) { return d.IsBound(method) ? "bound" : "learned"; };
  for (const std::string& robot : d.axes.robots) {
    const std::string metric = HeadlineMetric(d, robot);
    if (metric.empty()) continue;
    json noise = json::array();
    for (const auto& [k, g] : d.groups) {
      if (k.robot != robot || d.axes.noise_value.count(k.noise) == 0) continue;
      if (const auto s = StatOf(g, metric)) {
        noise.push_back({{"method", k.method},
                         {"load", k.load},
                         {"noise", d.axes.noise_value.at(k.noise)},
                         {"mean", s->mean},
                         {"n", s->n},
                         {"kind", kind(k.method)}});
      }
    }
    if (d.axes.noises.size() > 1 && !noise.empty()) {
      std::string y_title = MetricAxis(metric);
      const json scale = LogScale(noise, {"mean"}, &y_title);
      json y = {{"field", "mean"}, {"type", "quantitative"}, {"title", y_title}, {"scale", scale}};
      json spec = {{"$schema", "https://vega.github.io/schema/vega-lite/v6.json"},
                   {"title", robot + ": " + MetricTitle(metric) + " against sensor noise"},
                   {"data", {{"values", noise}}},
                   {"facet", {{"field", "load"}, {"type", "nominal"}, {"sort", d.axes.loads}}},
                   {"columns", 3},
                   {"spec",
                    {{"width", 260},
                     {"height", 160},
                     {"mark", {{"type", "line"}, {"point", true}, {"tooltip", true}}},
                     {"encoding",
                      {{"x",
                        {{"field", "noise"},
                         {"type", "quantitative"},
                         {"title", "joint-angle noise [rad]"}}},
                       {"y", y},
                       {"color", color},
                       {"strokeDash", dash}}}}}};
      h += page->Chart(spec,
                       "Noise robustness: each method's mean over seeds per noise level; the "
                       "bounds dashed.");
    }
    // around a sudden switch: the cells with exactly one switch
    for (const std::string& load : d.axes.loads) {
      const std::string lowest = d.axes.noises.empty() ? "" : d.axes.noises.front();
      json values = json::array();
      double at = std::numeric_limits<double>::quiet_NaN();
      for (const std::string& method : d.axes.methods) {
        const auto it = d.cells.find({robot, method, load, lowest});
        if (it == d.cells.end()) continue;
        std::vector<const json*> cells;
        for (const json* c : it->second) {
          const json& segs = c->at("metrics").value("segments", json::array());
          const json& s = c->at("series");
          if (c->at("status") == "failed" || segs.size() != 2 || !s.contains("t") ||
              !s.contains("tracking_error_rms"))
            continue;
          at = segs[1].value("start", at);
          cells.push_back(c);
        }
        if (cells.empty() || !std::isfinite(at)) continue;
        const json& t = cells.front()->at("series").at("t");
        std::size_t n = t.size();
        for (const json* c : cells)
          n = std::min(n, c->at("series").at("tracking_error_rms").size());
        const std::size_t step = std::max<std::size_t>(1, n / 300);
        for (std::size_t i = 0; i < n; i += step) {
          double sum = 0.0, lo = std::numeric_limits<double>::infinity(), hi = 0.0;
          int k = 0;
          for (const json* c : cells) {
            const json& v = c->at("series").at("tracking_error_rms")[i];
            if (!v.is_number()) continue;
            const double x = v.get<double>();
            sum += x;
            lo = std::min(lo, x);
            hi = std::max(hi, x);
            ++k;
          }
          if (k == 0) continue;
          values.push_back({{"method", method},
                            {"t", t[i].get<double>() - at},
                            {"mean", sum / k},
                            {"min", lo},
                            {"max", hi},
                            {"seeds", k},
                            {"kind", kind(method)}});
        }
      }
      if (values.empty()) continue;
      // a log axis with the page's floor: an exact zero (the first window) would break it
      std::string y_title = "RMS tracking error [rad]";
      const json scale = LogScale(values, {"mean", "min", "max"}, &y_title);
      json y = {{"field", "mean"}, {"type", "quantitative"}, {"title", y_title}, {"scale", scale}};
      json band_y = {{"field", "min"}, {"type", "quantitative"}, {"scale", scale}};
      const json x = {
          {"field", "t"}, {"type", "quantitative"}, {"title", "time since the switch [s]"}};
      const json tip = {{{"field", "method"}, {"type", "nominal"}},
                        {{"field", "t"}, {"type", "quantitative"}, {"format", ".2f"}},
                        {{"field", "mean"}, {"type", "quantitative"}, {"format", ".4g"}},
                        {{"field", "seeds"}, {"type", "quantitative"}}};
      json spec = {{"$schema", "https://vega.github.io/schema/vega-lite/v6.json"},
                   {"title", robot + ", " + load + ", noise " + lowest +
                                 ": tracking error around the switch, every method"},
                   {"data", {{"values", values}}},
                   {"width", 900},
                   {"height", 260},
                   {"layer", BandLayers(x, y, band_y, color, tip, 0.12,
                                        {{"type", "line"}, {"strokeWidth", 1.3}})}};
      spec["layer"][1]["encoding"]["strokeDash"] = dash;
      h += page->Chart(spec,
                       "The mean over seeds of the windowed RMS tracking error, the band from the "
                       "seeds' minimum to maximum; 0 is the switch; the bounds dashed.");
    }
  }
  return h;
}

}  // namespace

bool HasMethodCosts(const Results& r) {
  for (const json& c : r.cells) {
    if (c.contains("costs") && c.at("costs").is_object()) return true;
  }
  return false;
}

// "k of n seeds diverged or failed" between `open` and `close`, or "" when none did
std::string Lost(int lost, int cells, const char* open, const char* close) {
  if (lost == 0) return "";
  return open + std::to_string(lost) + " of " + std::to_string(cells) +
         " seeds diverged or failed" + close;
}

// a metric's mean and its interval (CiText) as Markdown text
std::string MdStat(const std::optional<Stat>& s) {
  if (!s) return "\u2013";
  return Num(s->mean) + (CiText(*s).empty() ? std::string() : " " + CiText(*s));
}

std::string MethodsComparedHtml(const ReportData& d, Page* page, std::string* markdown) {
  const auto costs = CostsOf(d.r);
  const auto na = NotApplicable(d.r);
  // the ranked tables use the lowest noise level; the noise chart shows the others
  const std::string noise = d.axes.noises.empty() ? "" : d.axes.noises.front();
  std::string h =
      "<p>Every method on the same robots, loads and noise: per robot and load a table ranked by "
      "the robot's headline metric at noise " +
      Esc(noise) +
      " (mean over seeds with its 95 % interval), with what each method needed and keeps "
      "(the cells' <code>costs</code>, means over the group's seeds): labeled training data [s] "
      "and its conditions, the models and the parameters it holds, and its CPU time per control "
      "step in the test at that load and noise [\u00b5s] with, below it, the method's own share "
      "(the total less the feedback-only bound's, the simulation's share). The bounds are listed "
      "apart with their kind and never ranked: the feedback-only <code>pd</code> and every "
      "privileged method (its cells' <code>costs.privileged</code>: the true dynamics, the true "
      "regressor or context, or data of the test condition), whatever its name. A method that "
      "does not apply to a load is listed as such, with the reason. A method that diverged or "
      "failed on some seeds has its means over the others and ranks below every method that "
      "finished all of them. After a robot's tables: its CPU per step per noise level, and the "
      "learned methods' aggregates across loads.</p>";
  for (const std::string& robot : d.axes.robots) {
    const std::string metric = HeadlineMetric(d, robot);
    if (metric.empty()) continue;
    const bool lower = LowerIsBetter(metric);
    h += "<h3>" + Esc(robot) + "</h3>\n";
    if (markdown != nullptr) *markdown += "### " + EscapeMarkdown(robot) + "\n\n";
    json scatter = json::array();
    for (const std::string& load : d.axes.loads) {
      struct Row {
        std::string method;
        std::optional<Stat> headline, fb, adapt;
        std::optional<std::pair<std::string, Stat>> estimate;
        int lost = 0, cells = 0;  // cells diverged or failed, of all the group's cells
        std::optional<Recovery> recovery = std::nullopt;  // of the adaptation time
      };
      std::vector<Row> learned, bounds;
      std::vector<std::pair<std::string, std::string>> not_applicable;
      for (const std::string& method : d.axes.methods) {
        const auto reason = na.find({robot, method, load});
        if (reason != na.end()) {
          not_applicable.push_back({method, reason->second});
          continue;
        }
        const auto g = d.groups.find({robot, method, load, noise});
        if (g == d.groups.end()) continue;
        Row row{method, StatOf(g->second, metric), StatOf(g->second, "feedback_ratio"),
                StatOf(g->second, "adaptation_time"), EstimateError(g->second)};
        row.recovery = RecoveryOf(g->second);
        if (const json& n = g->second->value("cells", json::object()); n.is_object()) {
          row.lost = n.value("diverged", 0) + n.value("failed", 0);
          row.cells = row.lost + n.value("ok", 0);
        }
        (d.IsBound(method) ? bounds : learned).push_back(row);
        const auto c = costs.find({robot, method, load, noise});
        if (row.headline && c != costs.end()) {
          scatter.push_back({{"method", method},
                             {"load", load},
                             {"error", row.headline->mean},
                             {"labeled_s", c->second.labeled_s + c->second.unlabeled_s},
                             {"us_per_step", c->second.test_us_per_step},
                             {"bound", d.IsBound(method)}});
        }
      }
      if (learned.empty() && bounds.empty()) continue;
      // a method that diverged or failed on some seeds ranks below every method that finished
      // them all: its mean is over the seeds it survived
      std::stable_sort(learned.begin(), learned.end(), [&](const Row& a, const Row& b) {
        if ((a.lost > 0) != (b.lost > 0)) return a.lost == 0;
        if (!a.headline || !b.headline) return a.headline.has_value() && !b.headline;
        return lower ? a.headline->mean < b.headline->mean : a.headline->mean > b.headline->mean;
      });
      h += "<h4>" + Esc(robot) + ", " + Esc(load) + "</h4>\n" +
           TableOpen({Th("rank"), Th("method", true), Th(MetricAxis(metric)), Th("feedback ratio"),
                      Th("adaptation time [s]"), Th("estimate error", true), Th("labeled data"),
                      Th("models"), Th("parameters"), Th("CPU per step [\u00b5s]: total, own")},
                     "compared");
      std::string md =
          "#### " + EscapeMarkdown(robot) + ", " + EscapeMarkdown(load) + ", noise " +
          EscapeMarkdown(noise) + "\n\n| rank | method | " + EscapeMarkdown(MetricAxis(metric)) +
          " | feedback ratio | adaptation time [s] | estimate error | labeled data [s] "
          "| models | parameters | CPU per step [\u00b5s] (own) |\n|" +
          std::string(":-|:-|") + "-:|-:|-:|:-|-:|-:|-:|-:|\n";
      auto row_html = [&](const Row& row, const std::string& rank) {
        const GroupKey key{robot, row.method, load, noise};
        const auto c = costs.find(key);
        const Cpu cpu = CpuOf(d, costs, key);
        const results::MethodBound bound = d.Bound(row.method);
        md += "| " + (rank.empty() ? "bound: " + bound.Label() : rank) + " | " +
              EscapeMarkdown(row.method) + Lost(row.lost, row.cells, " (", ")") + " | " +
              MdStat(row.headline) + " | " + MdStat(row.fb) + " | " +
              EscapeMarkdown(AdaptText(row.adapt, row.recovery)) + " | " +
              (row.estimate ? EscapeMarkdown(results::MetricTitle(row.estimate->first)) + " " +
                                  Num(row.estimate->second.mean)
                            : std::string("\u2013")) +
              " | ";
        if (c == costs.end()) {
          md += "\u2013 | \u2013 | \u2013 | \u2013 |\n";
        } else {
          const Costs& k = c->second;
          md += Num(k.labeled_s, "%.3g") +
                (k.unlabeled_s > 0 ? " + " + Num(k.unlabeled_s, "%.3g") + " unlabeled"
                                   : std::string()) +
                " | " + Num(k.models, "%.3g") + " | " + Num(k.parameters, "%.3g") + " | " +
                MdCpu(cpu) + " |\n";
        }
        std::string est = "<td class=\"na\">\u2013</td>";
        if (row.estimate) {
          est = "<td class=\"l\">" + Esc(results::MetricTitle(row.estimate->first)) + " " +
                Num(row.estimate->second.mean) + "</td>";
        }
        return "<tr data-robot=\"" + Esc(robot) + "\" data-method=\"" + Esc(row.method) +
               "\" data-load=\"" + Esc(load) + "\" data-noise=\"" + Esc(noise) + "\"" +
               d.BoundAttrs(row.method) +
               (row.lost > 0 ? " data-lost=\"" + std::to_string(row.lost) + "\"" : std::string()) +
               "><td>" + (rank.empty() ? "bound" : rank) + "</td>" +
               TdW("<a href=\"#" + Anchor("row", {robot, row.method, load, noise}) + "\">" +
                   Esc(row.method) + "</a>" +
                   (bound.is_bound() ? "<br><span class=\"n\">" + Esc(bound.Label()) + "</span>"
                                     : std::string()) +
                   Lost(row.lost, row.cells, "<br><span class=\"n warn\">", "</span>")) +
               Cell(row.headline, metric) + Cell(row.fb, "feedback_ratio") +
               AdaptCell(row.adapt, row.recovery) + est +
               CostCells(c == costs.end() ? nullptr : &c->second, cpu) + "</tr>\n";
      };
      for (std::size_t i = 0; i < learned.size(); ++i)
        h += row_html(learned[i], std::to_string(i + 1));
      for (const Row& b : bounds) h += row_html(b, "");
      for (const auto& [method, reason] : not_applicable) {
        h += "<tr data-robot=\"" + Esc(robot) + "\" data-method=\"" + Esc(method) +
             "\" data-load=\"" + Esc(load) +
             "\" data-not-applicable=\"true\"><td class=\"na\">"
             "\u2013</td>" +
             TdW(Esc(method)) + "<td class=\"na l\" colspan=\"8\">not applicable: " + Esc(reason) +
             "</td></tr>\n";
        md += "| \u2013 | " + EscapeMarkdown(method) +
              " | not applicable: " + EscapeMarkdown(reason) + " | | | | | | | |\n";
      }
      h += kTableClose;
      if (markdown != nullptr) *markdown += md + "\n";
    }
    h += CpuTable(d, costs, robot, markdown);
    h += AggregatesHtml(d, robot, metric, markdown);
    // accuracy against labeled data and against compute, the Pareto front of the learned
    // methods per load (no other is better in both)
    for (json& p : scatter) {
      for (const auto& [x, flag] : {std::pair<const char*, const char*>{"labeled_s", "pareto_data"},
                                    {"us_per_step", "pareto_cpu"}}) {
        bool front = !p.at("bound").get<bool>();
        for (const json& q : scatter) {
          if (&q == &p || q.at("load") != p.at("load") || q.at("bound").get<bool>()) continue;
          const double qe = q.at("error").get<double>(), pe = p.at("error").get<double>();
          const double qx = q.at(x).get<double>(), px = p.at(x).get<double>();
          const bool as_good = lower ? qe <= pe : qe >= pe;
          if (as_good && qx <= px && (qe != pe || qx < px)) front = false;
        }
        p[flag] = front;
      }
    }
    if (!scatter.empty()) {
      for (const auto& [x, title, flag] :
           {std::tuple<const char*, const char*, const char*>{"labeled_s", "training data [s]",
                                                              "pareto_data"},
            {"us_per_step", "CPU per test step [\u00b5s]", "pareto_cpu"}}) {
        std::string y_title = MetricAxis(metric);
        const json scale = LogScale(scatter, {"error"}, &y_title);
        json y = {
            {"field", "error"}, {"type", "quantitative"}, {"title", y_title}, {"scale", scale}};
        const json xenc = {{"field", x},
                           {"type", "quantitative"},
                           {"title", title},
                           {"axis", {{"format", "~g"}}},
                           {"scale", {{"type", "symlog"}}}};
        const json color = MethodColorBelow(d.axes.methods);
        const json tip = {{{"field", "method"}, {"type", "nominal"}},
                          {{"field", "load"}, {"type", "nominal"}},
                          {{"field", "error"}, {"type", "quantitative"}, {"format", ".4g"}},
                          {{"field", x}, {"type", "quantitative"}, {"format", ".4g"}},
                          {{"field", flag}, {"type", "nominal"}, {"title", "on the Pareto front"}}};
        const json front = {
            {"transform", json::array({{{"filter", std::string("datum.") + flag}}})},
            {"mark",
             {{"type", "line"}, {"color", "#888"}, {"strokeDash", {4, 3}}, {"tooltip", true}}},
            {"encoding",
             {{"x", xenc}, {"y", y}, {"order", {{"field", x}, {"type", "quantitative"}}}}}};
        const json points = {
            {"mark",
             {{"type", "point"},
              {"size", 70},
              {"filled", true},
              {"strokeWidth", 1.5},
              {"tooltip", true}}},
            {"encoding",
             {{"x", xenc},
              {"y", y},
              {"color", color},
              {"stroke", color},
              {"shape",
               {{"condition", {{"test", "datum.bound"}, {"value", "square"}}},
                {"value", "circle"}}},
              {"fillOpacity",
               {{"condition", {{"test", std::string("datum.") + flag}, {"value", 1}}},
                {"value", 0.05}}},
              {"tooltip", tip}}}};
        json spec = {
            {"$schema", "https://vega.github.io/schema/vega-lite/v6.json"},
            {"title", robot + ": " + MetricTitle(metric) + " against " +
                          (std::string(x) == "labeled_s" ? "training data" : "compute per step")},
            {"data", {{"values", scatter}}},
            {"facet", {{"field", "load"}, {"type", "nominal"}, {"sort", d.axes.loads}}},
            {"columns", 3}};
        spec["spec"] = {{"width", 260}, {"height", 170}, {"layer", json::array({front, points})}};
        h += page->Chart(spec,
                         std::string(std::string(x) == "labeled_s"
                                         ? "Training data: the seconds of labeled and unlabeled "
                                           "data the method learned from before the test. "
                                         : "CPU: the method's CPU time per control step of the "
                                           "test (total, simulation included) at noise " +
                                               Esc(noise) + ". ") +
                             "Filled: on the Pareto front of the learned methods (no other is as "
                             "accurate with less); squares: the bounds (feedback only and "
                             "privileged), never on the front; the dashed line joins the front.");
      }
    }
  }
  h += NoiseAndSwitchCharts(d, page);
  return h;
}

}  // namespace adb::report::internal
