// "Methods compared": every method of the results on the same robots, loads and noise, ranked
// per robot and load, with what each needs (the cells' costs: labeled data, models,
// parameters, CPU time per control step) beside what it achieves; accuracy against labeled data
// and against compute with the Pareto front; noise robustness; the tracking error around a
// sudden switch for every method on one chart.

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "common/terminal.h"
#include "report/report_data.h"

namespace adb::report::internal {
namespace {

// a method's costs on a robot: means over its finished cells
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

std::map<std::pair<std::string, std::string>, Costs> CostsOf(const Results& r) {
  std::map<std::pair<std::string, std::string>, Costs> out;
  for (const json& c : r.cells) {
    if (c.at("status") == "failed" || !c.contains("costs") || !c.at("costs").is_object()) continue;
    const json& k = c.at("costs");
    Costs& s = out[{c.at("labels").at("robot").get<std::string>(),
                    c.at("labels").at("method").get<std::string>()}];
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

std::string CostCells(const Costs* c) {
  if (c == nullptr) return "<td class=\"na\" colspan=\"4\">no costs recorded</td>";
  std::string data = Num(c->labeled_s, "%.3g") + " s";
  if (c->conditions > 0)
    data += " <span class=\"n\">" + Num(c->conditions, "%.0f") + " cond.</span>";
  if (c->unlabeled_s > 0) data += "<br>+ " + Num(c->unlabeled_s, "%.3g") + " s unlabeled";
  if (c->online) data += "<br><span class=\"n\">learns online</span>";
  if (c->privileged) data += "<br><span class=\"n\">privileged</span>";
  return "<td data-labeled-s=\"" + Exact(c->labeled_s) + "\">" + data + "</td><td>" +
         Num(c->models, "%.3g") + "</td><td>" + Num(c->parameters, "%.3g") +
         "</td><td data-us-per-step=\"" + Exact(c->test_us_per_step) + "\">" +
         Num(c->test_us_per_step, "%.3g") + "</td>";
}

// per robot: the headline metric against the noise level per method and load; the windowed
// tracking error around a sudden switch (loads with one switch), every method on one chart
// with its seeds' band
std::string NoiseAndSwitchCharts(const ReportData& d, Page* page) {
  std::string h;
  const json color = MethodColorBelow(d.axes.methods);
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
                         {"n", s->n}});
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
                       {"color", color}}}}}};
      h += page->Chart(spec, "Noise robustness: each method's mean over seeds per noise level.");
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
                            {"seeds", k}});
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
      h += page->Chart(spec,
                       "The mean over seeds of the windowed RMS tracking error, the band from the "
                       "seeds' minimum to maximum; 0 is the switch.");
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
      "(the cells' <code>costs</code>): labeled training data [s] and its conditions, the models "
      "and the parameters it holds, and its CPU time per control step in the test [\u00b5s]. "
      "The bounds <code>pd</code> and <code>oracle</code> are listed apart and not ranked; a "
      "method that does not apply to a load is listed as such, with the reason. A method that "
      "diverged or failed on some seeds has its means over the others and ranks below every "
      "method that finished all of them.</p>";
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
        const auto c = costs.find({robot, method});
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
                      Th("models"), Th("parameters"), Th("CPU per step [\u00b5s]")},
                     "compared");
      std::string md =
          "#### " + EscapeMarkdown(robot) + ", " + EscapeMarkdown(load) + ", noise " +
          EscapeMarkdown(noise) + "\n\n| rank | method | " + EscapeMarkdown(MetricAxis(metric)) +
          " | feedback ratio | adaptation time [s] | estimate error | labeled data [s] "
          "| models | parameters | CPU per step [\u00b5s] |\n|" +
          std::string(":-|:-|") + "-:|-:|-:|:-|-:|-:|-:|-:|\n";
      auto row_html = [&](const Row& row, const std::string& rank) {
        const auto c = costs.find({robot, row.method});
        md += "| " + (rank.empty() ? std::string("bound") : rank) + " | " +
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
                (k.privileged ? " (privileged)" : "") + " | " + Num(k.models, "%.3g") + " | " +
                Num(k.parameters, "%.3g") + " | " + Num(k.test_us_per_step, "%.3g") + " |\n";
        }
        std::string est = "<td class=\"na\">\u2013</td>";
        if (row.estimate) {
          est = "<td class=\"l\">" + Esc(results::MetricTitle(row.estimate->first)) + " " +
                Num(row.estimate->second.mean) + "</td>";
        }
        return "<tr data-robot=\"" + Esc(robot) + "\" data-method=\"" + Esc(row.method) +
               "\" data-load=\"" + Esc(load) + "\" data-noise=\"" + Esc(noise) + "\"" +
               (rank.empty() ? " data-bound=\"" + d.BoundKind(row.method) + "\"" : std::string()) +
               (row.lost > 0 ? " data-lost=\"" + std::to_string(row.lost) + "\"" : std::string()) +
               "><td>" + (rank.empty() ? "bound" : rank) + "</td>" +
               TdW("<a href=\"#" + Anchor("row", {robot, row.method, load, noise}) + "\">" +
                   Esc(row.method) + "</a>" +
                   Lost(row.lost, row.cells, "<br><span class=\"n warn\">", "</span>")) +
               Cell(row.headline, metric) + Cell(row.fb, "feedback_ratio") +
               AdaptCell(row.adapt, row.recovery) + est +
               CostCells(c == costs.end() ? nullptr : &c->second) + "</tr>\n";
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
                                           "test. ") +
                             "Filled: on the Pareto front of the learned methods (no other is as "
                             "accurate with less); squares: the bounds; the dashed line joins "
                             "the front.");
      }
    }
  }
  h += NoiseAndSwitchCharts(d, page);
  return h;
}

}  // namespace adb::report::internal
