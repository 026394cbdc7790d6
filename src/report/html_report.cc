// The HTML report of a result directory: tables, Vega-Lite charts, snapshots, comparisons.

#include "report/html_report.h"

#include <fcntl.h>
#include <stdio.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "common/config_error.h"
#include "common/json_io.h"
#include "common/terminal.h"
#include "report/report_data.h"
#include "results/metric_registry.h"
#include "results/result_dir.h"
#include "stats/gate.h"
#include "stats/stats.h"

namespace adb::report {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kVegaLiteSchema = "https://vega.github.io/schema/vega-lite/v6.json";
constexpr int kMaxSeriesPoints = 400;
// the baseline comparison's minimum effect: `adaptbench compare`'s default --min-effect
constexpr double kBaselineMinEffect = 0.05;  // per line in time-series charts (bin maxima beyond)

using namespace internal;  // NOLINT(google-build-using-namespace): the report's own parts

// ---------------------------------------------------------------------------------------------
// Vega-Lite building blocks

json Field(const std::string& field, const std::string& type, const std::string& title = "") {
  json f = {{"field", field}, {"type", type}};
  if (!title.empty()) f["title"] = title;
  return f;
}

json Tooltip(std::initializer_list<json> fields) {
  json a = json::array();
  for (const json& f : fields) a.push_back(f);
  return a;
}

json BaseSpec(const std::string& title, json values) {
  return {{"$schema", kVegaLiteSchema},
          {"title", title},
          {"data", {{"values", std::move(values)}}},
          {"config", {{"view", {{"stroke", "#ccc"}}}, {"axis", {{"labelFontSize", 11}}}}}};
}

json YScale(const std::string& metric) {
  if (MetricLogScale(metric)) return {{"type", "log"}};
  return {{"zero", false}};
}

// the y scale of `metric` over `values`: logarithmic with a floor where the registry says so
json YScaleOver(const std::string& metric, const json& values,
                std::initializer_list<const char*> fields, std::string* axis_title) {
  if (!MetricLogScale(metric)) return YScale(metric);
  return LogScale(values, fields, axis_title);
}

json MethodColor(const Axes& axes) {
  return {{"field", "method"},
          {"type", "nominal"},
          {"title", "method"},
          {"scale", MethodScale(axes.methods)},
          {"legend",
           {{"orient", "bottom"},
            {"columns", 2},
            {"labelLimit", 400},
            {"labelExpr", ShortLabelExpr(axes.methods)}}}};
}

// one point of a per-iteration curve: its labels with the mean, minimum and maximum over the
// seeds' values `v` (not empty)
json SeedPoint(const std::string& method, const std::string& load, const std::string& noise,
               int iteration, const std::vector<double>& v) {
  double sum = 0.0;
  for (double x : v) sum += x;
  return {{"method", method},
          {"load", load},
          {"noise", noise},
          {"iteration", iteration},
          {"mean", sum / v.size()},
          {"min", *std::min_element(v.begin(), v.end())},
          {"max", *std::max_element(v.begin(), v.end())},
          {"seeds", v.size()}};
}

// a chart of SeedPoint values against the iteration: per load (columns) and noise level (rows),
// the seeds' min-max band under the line through the means, coloured by method
// The width [px] a chart's facet columns must fit in (the page's content less a row header),
// and what each column adds to its plot width (the y axis, its labels and title, padding).
constexpr int kPageWidth = 1120;
constexpr int kPanelExtra = 90;
constexpr int kMinPanelWidth = 130;

// the plot width of `columns` facet columns of at most `width` px that fit the page; nullopt
// when even kMinPanelWidth does not (wrap the panels instead)
std::optional<int> FittingWidth(std::size_t columns, int width) {
  const int n = static_cast<int>(std::max<std::size_t>(columns, 1));
  const int fit = kPageWidth / n - kPanelExtra;
  if (fit >= width) return width;
  if (fit >= kMinPanelWidth) return fit;
  return std::nullopt;
}

// More methods than this are faceted (a panel each) rather than overlaid.
constexpr std::size_t kMaxOverlaid = 6;

json SeedBandChart(json spec, const Axes& axes, const std::string& x_title, const json& y,
                   const json& band_y, const char* format, int width, int height) {
  const json x = Field("iteration", "quantitative", x_title);
  const json tip = Tooltip({Field("method", "nominal"),
                            Field("load", "nominal"),
                            Field("noise", "nominal"),
                            Field("iteration", "quantitative"),
                            {{"field", "mean"}, {"type", "quantitative"}, {"format", format}},
                            {{"field", "min"}, {"type", "quantitative"}, {"format", format}},
                            {{"field", "max"}, {"type", "quantitative"}, {"format", format}},
                            Field("seeds", "quantitative")});
  // loads as columns and noise levels as rows, narrower panels for many loads; too many for
  // the page: one panel per (load, noise) wrapped into rows
  const std::optional<int> fit = FittingWidth(axes.loads.size(), width);
  if (fit) {
    spec["facet"] = {
        {"column", {{"field", "load"}, {"type", "nominal"}, {"sort", axes.loads}}},
        {"row",
         {{"field", "noise"}, {"type", "nominal"}, {"title", "noise"}, {"sort", axes.noises}}}};
    width = *fit;
  } else {
    std::vector<std::string> order;
    for (const std::string& l : axes.loads)
      for (const std::string& n : axes.noises) order.push_back(l + ", noise " + n);
    for (json& v : spec.at("data").at("values"))
      v["panel"] = v.at("load").get<std::string>() + ", noise " + v.at("noise").get<std::string>();
    width = kMinPanelWidth;
    spec["facet"] = {{"field", "panel"}, {"type", "nominal"}, {"title", nullptr}, {"sort", order}};
    spec["columns"] = kPageWidth / (kMinPanelWidth + kPanelExtra);
  }
  spec["spec"] = {
      {"width", width},
      {"height", height},
      {"layer",
       {{{"mark", {{"type", "area"}, {"opacity", 0.18}, {"tooltip", true}}},
         {"encoding",
          {{"x", x},
           {"y", band_y},
           {"y2", {{"field", "max"}}},
           {"color", MethodColor(axes)},
           {"tooltip", tip}}}},
        {{"mark", {{"type", "line"}, {"point", true}}},
         {"encoding", {{"x", x}, {"y", y}, {"color", MethodColor(axes)}, {"tooltip", tip}}}}}}};
  return spec;
}

// many methods: a panel per method (wrapped to fit the page), a line per load with its seeds'
// band, the same y scale in every panel so that they compare
json MethodPanels(json spec, const Axes& axes, const json& y, const json& band_y) {
  const json x = Field("iteration", "quantitative", "iteration");
  const json tip = Tooltip({Field("method", "nominal"),
                            Field("load", "nominal"),
                            Field("noise", "nominal"),
                            Field("iteration", "quantitative"),
                            {{"field", "mean"}, {"type", "quantitative"}, {"format", ".4g"}},
                            {{"field", "min"}, {"type", "quantitative"}, {"format", ".4g"}},
                            {{"field", "max"}, {"type", "quantitative"}, {"format", ".4g"}},
                            Field("seeds", "quantitative")});
  const json color = {{"field", "load"},
                      {"type", "nominal"},
                      {"title", "load"},
                      {"scale", {{"domain", axes.loads}}},
                      {"legend", {{"orient", "bottom"}, {"columns", 4}, {"labelLimit", 300}}}};
  constexpr int kWidth = 190;
  spec["facet"] = {
      {"field", "method"},
      {"type", "nominal"},
      {"title", nullptr},
      {"sort", axes.methods},
      {"header", {{"labelLimit", kWidth + 40}, {"labelExpr", ShortLabelExpr(axes.methods)}}}};
  spec["columns"] = kPageWidth / (kWidth + kPanelExtra);
  spec["spec"] = {
      {"width", kWidth},
      {"height", 110},
      {"layer", BandLayers(x, y, band_y, color, tip, 0.15, {{"type", "line"}, {"point", true}})}};
  return spec;
}

// ---------------------------------------------------------------------------------------------
// the report's sections

struct Builder {
  const Results& r;
  const Results* base;
  fs::path reports_dir;
  ReportData data;
  const Axes& axes;
  const std::map<GroupKey, const json*>& groups;
  Page page;
  // filled by ComputeBaseline(), shown by the headline and the baseline section
  std::string baseline_html;
  int regressions = 0, improvements = 0;
  std::string paper_markdown;     // paper_figures.md
  std::string compared_markdown;  // methods_compared.md

  Builder(const Results& results, const Results* baseline, fs::path reports, std::string href)
      : r(results),
        base(baseline),
        reports_dir(std::move(reports)),
        data(results, baseline, std::move(href)),
        axes(data.axes),
        groups(data.groups),
        page("adaptbench report: " + Title()) {}

  std::string Title() const {
    std::string t = r.sweep_name.empty() ? r.dir.filename().string() : r.sweep_name;
    return t.empty() ? r.dir.string() : t;
  }

  std::vector<const json*> CellsOf(const std::string& robot) const {
    std::vector<const json*> v;
    for (const json& c : r.cells) {
      if (c.at("labels").at("robot") == robot) v.push_back(&c);
    }
    return v;
  }

  // ----- intro
  void Intro() {
    int ok = 0, diverged = 0, failed = 0;
    for (const json& c : r.cells) {
      const std::string s = c.at("status").get<std::string>();
      (s == "ok" ? ok : s == "diverged" ? diverged : failed) += 1;
    }
    std::string h = "<p class=\"intro\">Results <code>" + Esc(r.dir.string()) + "</code>";
    if (!r.sweep_name.empty()) h += ", sweep <b>" + Esc(r.sweep_name) + "</b>";
    h += ": " + std::to_string(r.cells.size()) + " cells (" + std::to_string(ok) + " ok, " +
         std::to_string(diverged) + " diverged, " + std::to_string(failed) + " failed";
    if (!r.unreadable.empty())
      h += ", <b>" + std::to_string(r.unreadable.size()) + " unreadable</b>";
    if (!r.not_run.empty()) h += ", <b>" + std::to_string(r.not_run.size()) + " not run</b>";
    h += ")";
    if (base != nullptr) h += "; compared with <code>" + Esc(base->dir.string()) + "</code>";
    h += ".</p>";
    if (r.sweep.is_object() && r.sweep.contains("sweep") && r.sweep.at("sweep").is_object() &&
        r.sweep.at("sweep").contains("description") &&
        r.sweep.at("sweep").at("description").is_string()) {
      h += "<p class=\"intro\">" + Esc(r.sweep.at("sweep").at("description").get<std::string>()) +
           "</p>";
    }
    if (!r.not_run.empty()) {
      h += "<p class=\"note warn\">The run was interrupted: " + std::to_string(r.not_run.size()) +
           " cells are still to run (<a href=\"#failures\">listed</a>); <code>adaptbench run "
           "--resume</code> into this directory runs them. The tables cover the finished "
           "cells.</p>";
    }
    if (failed + diverged + static_cast<int>(r.unreadable.size()) > 0) {
      h += "<p class=\"note warn\">Some cells did not finish cleanly: see <a href=\"#failures\">"
           "failures</a>. Summary statistics are over the finished cells only.</p>";
    }
    page.SetIntro(h);
  }

  // ----- summary tables
  // at most this many metric columns per table, so that a table fits a 1280 px page; more
  // metrics continue in a second table with the same rows
  static constexpr std::size_t kMetricsPerTable = 6;

  // the notes a robot's numbers need where they would surprise
  std::string SurprisingMetrics(const std::string& robot) const {
    bool oracle_noise = false, large_nmse = false;
    for (const auto& [k, g] : groups) {
      if (k.robot != robot) continue;
      const auto s = StatOf(g, "nmse");
      if (!s) continue;
      const bool noisy = axes.noise_value.count(k.noise) && axes.noise_value.at(k.noise) > 0;
      if (data.NameOf(k.method) == "oracle" && noisy && s->mean > 1e-6) oracle_noise = true;
      if (s->mean > 1.0) large_nmse = true;
    }
    std::string h;
    if (oracle_noise) {
      h += "<p class=\"note\"><b>Why the oracle's nMSE is not zero under sensor noise:</b> the "
           "oracle predicts the torque from the <i>measured</i> joint angles, velocities and "
           "accelerations, which carry the sensor noise (the accelerations differentiated from "
           "noisy angles, so amplified). Its nMSE measures the sensor, not a model; a learned "
           "model averages the noise over many samples and can predict better. Its control "
           "uses the desired trajectory and stays the lower bound on tracking error.</p>";
    }
    if (large_nmse) {
      h += "<p class=\"note\"><b>nMSE above 1:</b> nMSE is the squared torque error over the "
           "variance of the true torque, per joint, averaged over joints. A joint whose torque "
           "hardly varies along the trajectory (the last wrist joints of a 7-joint arm) has a "
           "tiny variance, so small absolute errors give a large nMSE there and dominate the "
           "average. Read it with the tracking and task-space errors.</p>";
    }
    return h;
  }

  // the recovery of a group whose adaptation time is censored (k < n); nullopt otherwise
  static std::optional<Recovery> CensoredAdaptation(const json* g) {
    const auto rec = RecoveryOf(g);
    if (!rec || !rec->censored()) return std::nullopt;
    return rec;
  }

  // a summary table cell of a censored adaptation time: marked, with k of n, never best
  static std::string CensoredAdaptationCell(const Recovery& rec, const std::optional<Stat>& s) {
    const double sort = s ? s->mean : rec.censored_at.value_or(0.0);
    std::string v =
        "<span class=\"censored-tag\">censored</span> " +
        Esc(CensoredAdaptationText(rec, s ? std::optional<double>(s->mean) : std::nullopt));
    return "<td class=\"censored\" data-metric=\"adaptation_time\" data-censored=\"" +
           std::to_string(rec.k) + " of " + std::to_string(rec.n) + "\"" +
           (s ? " data-mean=\"" + Exact(s->mean) + "\"" : std::string()) +
           (rec.censored_at ? " data-censored-at=\"" + Exact(*rec.censored_at) + "\""
                            : std::string()) +
           " data-sort=\"" + Exact(rec.k == 0 ? 1e300 : sort) + "\">" + v + "</td>";
  }

  void SummaryTables() {
    std::string h =
        "<p>Mean over seeds, with its 95 % confidence interval below it, from "
        "<code>summary.json</code>: \u00b1 half the interval of the mean (Student t), or "
        "[low, high] where the interval is not symmetric (on the log scale for positive "
        "metrics, the logit scale for shares, cut to the metric's domain, a bootstrap; the "
        "tooltip names it); none with fewer than 3 seeds or identical ones. n is shown where "
        "fewer seeds than the row's cells have the value, n=1 where every seed gave the same "
        "value. \u2605 marks the best learned method of each load and noise level "
        "per column (lower is better, except accuracies); <span class=\"bound-tag\">bound"
        "</span> marks the bounds, which are never starred: the feedback-only <code>pd</code> and "
        "every privileged method (its cells' <code>costs.privileged</code>: true dynamics, true "
        "regressor or context, data of the test condition; hover the tag for what). The "
        "cells column links each seed's cell file; \u2197 goes to the row's charts. Click a "
        "column to sort. Download: <a href=\"summary.csv\" download>summary.csv</a>, "
        "<a href=\"cells.csv\" download>cells.csv</a>. An adaptation time is the mean over "
        "the (seed, switch) pairs whose error returned within the band of its level before the "
        "switch; where some never did it is marked <span class=\"censored-tag\">censored</span> "
        "with \u201ck of n recovered\u201d (\u201c&gt; T s\u201d when none did: T the time "
        "observed after the switch) and is never starred.</p>";
    for (const std::string& robot : axes.robots) {
      const std::vector<std::string> metrics = MetricsOfRobot(r, robot);
      std::vector<GroupKey> keys;
      for (const auto& [k, g] : groups) {
        if (k.robot == robot) keys.push_back(k);
      }
      std::sort(keys.begin(), keys.end(),
                [&](const GroupKey& a, const GroupKey& b) { return axes.Less(a, b); });
      // the best learned mean per (load, noise) and metric, and whether the learned differ
      using Block = std::tuple<std::string, std::string, std::string>;
      std::map<Block, double> best, first;
      std::map<Block, int> count;
      std::map<Block, bool> all_equal;
      for (const GroupKey& k : keys) {
        if (data.IsBound(k.method)) continue;
        for (const std::string& m : metrics) {
          const auto s = StatOf(groups.at(k), m);
          if (!s) continue;
          // a censored adaptation time (some switch never recovered) is never a best value
          if (m == "adaptation_time" && CensoredAdaptation(groups.at(k))) continue;
          const Block bk = std::make_tuple(k.load, k.noise, m);
          count[bk] += 1;
          if (first.count(bk) == 0) {
            first[bk] = s->mean;
            all_equal[bk] = true;
          } else if (first[bk] != s->mean) {
            all_equal[bk] = false;
          }
          const auto it = best.find(bk);
          if (it == best.end() ||
              (LowerIsBetter(m) ? s->mean < it->second : s->mean > it->second)) {
            best[bk] = s->mean;
          }
        }
      }
      h += "<h3 id=\"" + Anchor("summary", {robot}) + "\">" + Esc(robot) + "</h3>\n";
      const std::size_t parts =
          std::max<std::size_t>(1, (metrics.size() + kMetricsPerTable - 1) / kMetricsPerTable);
      for (std::size_t part = 0; part < parts; ++part) {
        const auto from = metrics.begin() + static_cast<std::ptrdiff_t>(part * kMetricsPerTable);
        const auto to = metrics.begin() + static_cast<std::ptrdiff_t>(std::min(
                                              metrics.size(), (part + 1) * kMetricsPerTable));
        const std::vector<std::string> shown(from, to);
        if (parts > 1) {
          h += "<h4>" + Esc(robot) + ", table " + std::to_string(part + 1) + " of " +
               std::to_string(parts) + ": " + Esc(MetricTitle(shown.front())) + " to " +
               Esc(MetricTitle(shown.back())) + "</h4>\n";
        }
        std::vector<std::string> heads = {Th("method", true), Th("load", true), Th("noise", true),
                                          Th("cells", true)};
        for (const std::string& m : shown) heads.push_back(Th(MetricAxis(m)));
        h += TableOpen(heads, "sortable summary");
        for (const GroupKey& k : keys) {
          const json& g = *groups.at(k);
          int ok = 0;
          std::string cells;
          if (g.contains("cells") && g.at("cells").is_object()) {
            const json& c = g.at("cells");
            ok = c.value("ok", 0);
            cells = std::to_string(ok) + " ok";
            if (c.value("diverged", 0) > 0)
              cells += ", " + std::to_string(c.value("diverged", 0)) + " div.";
            if (c.value("failed", 0) > 0)
              cells += ", " + std::to_string(c.value("failed", 0)) + " failed";
          }
          const std::string links = data.CellLinks(k);
          if (!links.empty()) cells += "<br><span class=\"links\">" + links + "</span>";
          const bool block =
              &k == &keys.front() || k.load != (&k - 1)->load || k.noise != (&k - 1)->noise;
          const bool bound = data.IsBound(k.method);
          const std::string method = Esc(k.method) + data.BoundTag(k.method) +
                                     " <a class=\"to-charts\" href=\"#" + ChartAnchor(k) +
                                     "\" title=\"this row's charts\">\u2197</a>";
          h += std::string("<tr") +
               (part == 0 ? " id=\"" + Anchor("row", {k.robot, k.method, k.load, k.noise}) + "\""
                          : std::string()) +
               (block ? " class=\"block\"" : "") + " data-robot=\"" + Esc(k.robot) +
               "\" data-method=\"" + Esc(k.method) + "\" data-load=\"" + Esc(k.load) +
               "\" data-noise=\"" + Esc(k.noise) + "\"" + data.BoundAttrs(k.method) + ">" +
               TdW(method) + TdW(Esc(k.load)) + TdL(Esc(k.noise)) + TdL(cells);
          for (const std::string& m : shown) {
            const auto s = StatOf(&g, m);
            if (m == "adaptation_time") {
              if (const auto rec = CensoredAdaptation(&g)) {
                h += CensoredAdaptationCell(*rec, s);
                continue;
              }
            }
            if (!s) {
              h += "<td class=\"na\" data-metric=\"" + Esc(m) + "\">\u2013</td>";
              continue;
            }
            const Block bk = std::make_tuple(k.load, k.noise, m);
            const bool is_best = !bound && count[bk] > 1 && s->mean == best[bk] && !all_equal[bk] &&
                                 m != "adaptation_censored" && m != "settling_censored";
            std::string v = Num(s->mean);
            v += CiSpan(*s, "<br>");
            if (s->n != ok) v += " <span class=\"n\">n=" + std::to_string(s->n) + "</span>";
            h += std::string("<td") + (is_best ? " class=\"best\"" : "") + " data-metric=\"" +
                 Esc(m) + "\" data-mean=\"" + Exact(s->mean) + "\" data-sort=\"" + Exact(s->mean) +
                 "\">" + v + "</td>";
          }
          h += "</tr>\n";
        }
        h += kTableClose;
      }
      h += SurprisingMetrics(robot);
    }
    page.AddSection("summary", "Summary", h);
  }

  // where a summary row's \u2197 goes: the tracking error around the switches of its load and
  // noise when it switches, else the robot's learning curves
  std::string ChartAnchor(const GroupKey& k) const {
    if (switch_charts.count({k.robot, k.load, k.noise}) != 0)
      return Anchor("switch", {k.robot, k.load, k.noise});
    return Anchor("learning", {k.robot});
  }
  // (robot, load, noise) with a chart of the tracking error around switches
  std::set<std::tuple<std::string, std::string, std::string>> switch_charts;

  // ----- learning curves
  void LearningCurves() {
    std::string h =
        "<p>Each metric at the end of every iteration (averaged over joints), against the "
        "iteration: the line is the mean over seeds, the band spans the seeds' minimum to "
        "maximum. One panel per load (columns) and noise level (rows).</p>";
    int charts = 0;
    for (const std::string& robot : axes.robots) {
      // (method, load, noise, iteration, metric) -> values over seeds
      std::map<std::tuple<std::string, std::string, std::string, int, std::string>,
               std::vector<double>>
          acc;
      std::set<std::string> present;
      for (const json* c : CellsOf(robot)) {
        if (!Finished(*c) || !c->at("metrics").contains("per_iteration")) continue;
        const GroupKey k = KeyOfCell(*c);
        for (const json& it : c->at("metrics").at("per_iteration")) {
          if (!it.is_object() || !it.contains("iteration")) continue;
          const int i = it.at("iteration").get<int>();
          for (const auto& [name, v] : it.items()) {
            if (MetricRank(name) >= results::Metrics().size()) continue;
            const auto x = JointMean(v);
            if (!x || !std::isfinite(*x)) continue;
            acc[{k.method, k.load, k.noise, i, name}].push_back(*x);
            present.insert(name);
          }
        }
      }
      std::vector<std::string> metrics(present.begin(), present.end());
      SortMetrics(&metrics);
      if (metrics.empty()) continue;
      h += "<h3 id=\"" + Anchor("learning", {robot}) + "\">" + Esc(robot) +
           "</h3>\n<div class=\"charts\">";
      for (const std::string& metric : metrics) {
        json values = json::array();
        for (const auto& [key, v] : acc) {
          const auto& [method, load, noise, iteration, name] = key;
          if (name == metric) values.push_back(SeedPoint(method, load, noise, iteration, v));
        }
        std::string title = MetricAxis(metric);
        const json scale = YScaleOver(metric, values, {"mean", "min", "max"}, &title);
        json y = Field("mean", "quantitative", title);
        y["scale"] = scale;
        json band_y = Field("min", "quantitative");
        band_y["scale"] = scale;
        const std::string name = robot + ": " + MetricTitle(metric) + " per iteration";
        if (axes.methods.size() <= kMaxOverlaid) {
          json spec =
              SeedBandChart(BaseSpec(name, values), axes, "iteration", y, band_y, ".4g", 220, 150);
          spec["resolve"] = {{"scale", {{"y", "independent"}}}};
          h += page.Chart(spec);
          ++charts;
          continue;
        }
        // many methods: a chart per noise level, a row of panels per method
        for (const std::string& noise : axes.noises) {
          json part = json::array();
          for (const json& v : values) {
            if (v.at("noise") == noise) part.push_back(v);
          }
          if (part.empty()) continue;
          json spec = MethodPanels(BaseSpec(name + ", noise " + noise, part), axes, y, band_y);
          h += page.Chart(spec);
          ++charts;
        }
      }
      h += "</div>";
    }
    if (charts == 0) h += "<p>No per-iteration metrics in these results.</p>";
    page.AddSection("learning", "Learning curves", h);
  }

  // ----- tracking error around context switches
  static json Decimated(const json& t, const json& y, int max_points) {
    // bins of equal count; each keeps its largest value (errors' peaks stay visible)
    json out = json::array();
    const std::size_t n = std::min(t.size(), y.size());
    const std::size_t bin = std::max<std::size_t>(1, (n + max_points - 1) / max_points);
    for (std::size_t i = 0; i < n; i += bin) {
      double best = -std::numeric_limits<double>::infinity();
      bool any = false;
      for (std::size_t j = i; j < std::min(n, i + bin); ++j) {
        if (y[j].is_number() && y[j].get<double>() > best) {
          best = y[j].get<double>();
          any = true;
        }
      }
      if (any && t[i].is_number()) out.push_back({t[i].get<double>(), best});
    }
    return out;
  }

  // the lowest-seed finished cell of each method for (robot, load, noise), in method order
  std::vector<const json*> OnePerMethod(const std::string& robot, const std::string& load,
                                        const std::string& noise) const {
    std::map<std::string, const json*> pick;
    for (const json& c : r.cells) {
      const GroupKey k = KeyOfCell(c);
      if (k.robot != robot || k.load != load || k.noise != noise || !Finished(c)) continue;
      auto& p = pick[k.method];
      if (p == nullptr || c.at("seed").get<long long>() < p->at("seed").get<long long>()) p = &c;
    }
    std::vector<const json*> v;
    for (const std::string& m : axes.methods) {
      if (pick.count(m) != 0) v.push_back(pick.at(m));
    }
    return v;
  }

  // one cell per method of (robot, load, noise) when the load switches and a cell has the
  // windowed tracking error, else none
  std::vector<const json*> SwitchCells(const std::string& robot, const std::string& load,
                                       const std::string& noise) const {
    const std::vector<const json*> cells = OnePerMethod(robot, load, noise);
    bool switching = false, series = false;
    for (const json* c : cells) {
      const json& m = c->at("metrics");
      if (m.contains("segments") && m.at("segments").size() > 1) switching = true;
      const json& s = c->at("series");
      if (s.contains("tracking_error_rms") && s.contains("t")) series = true;
    }
    return switching && series ? cells : std::vector<const json*>{};
  }
  void FindSwitchCharts() {
    for (const std::string& robot : axes.robots)
      for (const std::string& load : axes.loads)
        for (const std::string& noise : axes.noises)
          if (!SwitchCells(robot, load, noise).empty()) switch_charts.insert({robot, load, noise});
  }

  void Switches() {
    std::string h =
        "<p>The windowed RMS tracking error over the episode for the loads that switch, one "
        "seed (the lowest) per method, at each noise level. Grey rules mark the context "
        "switches; a method's dots mark where its error was back within the band of its own "
        "settled level before the switch (switch + adaptation time; the band is 1.2 \u00d7 that "
        "level + 0.001 rad unless the sweep's episode sets <code>adaptation_factor</code> and "
        "<code>adaptation_delta</code>). A hollow dot at the end of the segment when censored: "
        "the error had not returned by the next switch or the end of the episode. A switch "
        "without a settled level before it (the first, or one after a segment shorter than "
        "four windows) has no dot.</p>";
    int charts = 0;
    for (const std::string& robot : axes.robots) {
      for (const std::string& load : axes.loads) {
        for (const std::string& noise : axes.noises) {
          const std::vector<const json*> cells = SwitchCells(robot, load, noise);
          if (cells.empty()) continue;
          json lines = json::array(), switches = json::array(), settled = json::array();
          std::set<double> switch_times;
          for (const json* c : cells) {
            const std::string method = c->at("labels").at("method").get<std::string>();
            const json& s = c->at("series");
            const char* key = s.contains("tracking_error_rms") ? "tracking_error_rms" : nullptr;
            if (key == nullptr || !s.contains("t")) continue;
            for (const json& p : Decimated(s.at("t"), s.at(key), kMaxSeriesPoints)) {
              lines.push_back(
                  {{"method", method}, {"t", p[0]}, {"error", p[1]}, {"seed", c->at("seed")}});
            }
            const json& segs = c->at("metrics").value("segments", json::array());
            for (std::size_t i = 1; i < segs.size(); ++i) {
              const auto start = OptNumber(segs[i].value("start", json()));
              if (!start) continue;
              switch_times.insert(*start);
              const auto at = OptNumber(segs[i].value("adaptation_time", json()));
              if (at) {
                settled.push_back(
                    {{"method", method},
                     {"t", *start + *at},
                     {"adaptation_time", *at},
                     {"switch", *start},
                     {"payload", segs[i].value("payload", json())},
                     {"censored", segs[i].value("censored", json(false)) == true},
                     {"switch_error_ratio", segs[i].value("switch_error_ratio", json())}});
              }
            }
          }
          if (lines.empty()) continue;
          for (double t : switch_times) switches.push_back({{"t", t}});
          json spec = BaseSpec(
              robot + ", " + load + ", noise " + noise + ": tracking error around switches",
              json::array());
          spec.erase("data");
          const json x = Field("t", "quantitative", "time [s]");
          json layers = json::array();
          layers.push_back(
              {{"data", {{"values", switches}}},
               {"mark",
                {{"type", "rule"}, {"color", "#999"}, {"strokeDash", {3, 3}}, {"tooltip", true}}},
               {"encoding",
                {{"x", x},
                 {"tooltip", Tooltip({{{"field", "t"},
                                       {"type", "quantitative"},
                                       {"title", "switch [s]"},
                                       {"format", ".3f"}}})}}}});
          std::string y_title = "RMS tracking error [rad]";
          const json scale = LogScale(lines, {"error"}, &y_title);
          json y = Field("error", "quantitative", y_title);
          y["scale"] = scale;
          layers.push_back(
              {{"data", {{"values", lines}}},
               {"mark",
                {{"type", "line"},
                 {"strokeWidth", 1.2},
                 {"point", {{"size", 6}, {"opacity", 0}}},
                 {"tooltip", true}}},
               {"encoding",
                {{"x", x},
                 {"y", y},
                 {"color", MethodColor(axes)},
                 {"tooltip",
                  Tooltip({Field("method", "nominal"),
                           {{"field", "t"}, {"type", "quantitative"}, {"format", ".3f"}},
                           {{"field", "error"}, {"type", "quantitative"}, {"format", ".4g"}},
                           Field("seed", "quantitative")})}}}});
          if (!settled.empty()) {
            layers.push_back(
                {{"data", {{"values", settled}}},
                 {"mark", {{"type", "point"}, {"size", 50}, {"strokeWidth", 2}, {"tooltip", true}}},
                 {"encoding",
                  {{"x", x},
                   {"y", {{"value", 8}}},
                   {"color", MethodColor(axes)},
                   {"fill",
                    {{"condition", {{"test", "datum.censored"}, {"value", "white"}}},
                     {"field", "method"},
                     {"type", "nominal"},
                     {"legend", nullptr},
                     {"scale", MethodScale(axes.methods)}}},
                   {"shape", {{"value", "triangle-down"}}},
                   {"tooltip",
                    Tooltip({Field("method", "nominal"),
                             Field("payload", "nominal"),
                             {{"field", "switch"}, {"type", "quantitative"}, {"format", ".3f"}},
                             {{"field", "adaptation_time"},
                              {"type", "quantitative"},
                              {"title", "adaptation time [s]"},
                              {"format", ".3f"}},
                             Field("censored", "nominal"),
                             {{"field", "switch_error_ratio"},
                              {"type", "quantitative"},
                              {"title", "switch error ratio"},
                              {"format", ".3g"}}})}}}});
          }
          spec["layer"] = layers;
          spec["width"] = 880;
          spec["height"] = 220;
          h += "<div id=\"" + Anchor("switch", {robot, load, noise}) + "\">" + page.Chart(spec) +
               "</div>";
          ++charts;
        }
      }
    }
    if (charts == 0) h += "<p>No cell in these results switches its load.</p>";
    page.AddSection("switches", "Tracking error around context switches", h);
  }

  // ----- noise robustness
  void NoiseCurves() {
    std::string h =
        "<p>Each metric's mean over seeds against the sensor-noise level (joint-angle noise, "
        "standard deviation [rad]; the noise label when it is not numeric), with its 95 % "
        "confidence interval; one panel per load. Adaptation times are drawn only where every "
        "switch recovered (the summary tables give the censored ones).</p>";
    int charts = 0;
    for (const std::string& robot : axes.robots) {
      std::set<std::string> robot_noises;
      for (const auto& [k, g] : groups) {
        if (k.robot == robot) robot_noises.insert(k.noise);
      }
      if (robot_noises.size() < 2) continue;
      h += "<h3>" + Esc(robot) + "</h3>\n<div class=\"charts\">";
      for (const std::string& metric : MetricsOfRobot(r, robot)) {
        if (std::find(std::begin(kCurveMetrics), std::end(kCurveMetrics), metric) ==
                std::end(kCurveMetrics) &&
            metric.rfind("context_accuracy", 0) != 0 && metric != "adaptation_time") {
          continue;
        }
        json values = json::array();
        bool numeric = true;
        for (const auto& [k, g] : groups) {
          if (k.robot != robot) continue;
          const auto s = StatOf(g, metric);
          if (!s) continue;
          // a censored adaptation time is no point on a curve of times (the summary says k of n)
          if (metric == "adaptation_time" && CensoredAdaptation(g)) continue;
          if (axes.noise_value.count(k.noise) == 0) numeric = false;
          values.push_back(
              {{"method", k.method},
               {"load", k.load},
               {"noise", k.noise},
               {"level", axes.noise_value.count(k.noise) ? json(axes.noise_value.at(k.noise))
                                                         : json(nullptr)},
               {"mean", s->mean},
               {"lo", s->lo},
               {"hi", s->hi},
               {"n", s->n}});
        }
        if (values.empty()) continue;
        // on a log axis a lower bound at or below zero is drawn at the smallest positive value
        if (MetricLogScale(metric)) {
          double floor = std::numeric_limits<double>::infinity();
          for (const json& v : values) {
            for (const char* f : {"mean", "lo", "hi"}) {
              if (v.at(f).get<double>() > 0) floor = std::min(floor, v.at(f).get<double>());
            }
          }
          for (json& v : values) {
            const double lo = v.at("lo").get<double>();
            v["lo_drawn"] = lo > 0 || !std::isfinite(floor) ? lo : floor;
          }
        } else {
          for (json& v : values) v["lo_drawn"] = v.at("lo");
        }
        json spec = BaseSpec(robot + ": " + MetricTitle(metric) + " against noise", values);
        const json x = numeric ? Field("level", "quantitative", "noise level")
                               : json{{"field", "noise"},
                                      {"type", "ordinal"},
                                      {"sort", axes.noises},
                                      {"title", "noise"}};
        std::string title = MetricAxis(metric);
        const json scale = YScaleOver(metric, values, {"mean", "lo_drawn", "hi"}, &title);
        json y = Field("mean", "quantitative", title);
        y["scale"] = scale;
        json lo = Field("lo_drawn", "quantitative");
        lo["scale"] = scale;
        const json tip = Tooltip(
            {Field("method", "nominal"),
             Field("load", "nominal"),
             Field("noise", "nominal"),
             {{"field", "mean"}, {"type", "quantitative"}, {"format", ".4g"}},
             {{"field", "lo"}, {"type", "quantitative"}, {"title", "ci95 low"}, {"format", ".4g"}},
             {{"field", "hi"}, {"type", "quantitative"}, {"title", "ci95 high"}, {"format", ".4g"}},
             Field("n", "quantitative")});
        spec["facet"] = {{"field", "load"}, {"type", "nominal"}, {"sort", axes.loads}};
        spec["columns"] =
            kPageWidth /
            (FittingWidth(axes.loads.size(), 200).value_or(kMinPanelWidth) + kPanelExtra);
        spec["resolve"] = {{"scale", {{"y", "independent"}}}};
        spec["spec"] = {
            {"width", FittingWidth(axes.loads.size(), 200).value_or(kMinPanelWidth)},
            {"height", 150},
            {"layer",
             {{{"mark", {{"type", "rule"}, {"tooltip", true}}},
               {"encoding",
                {{"x", x},
                 {"y", lo},
                 {"y2", {{"field", "hi"}}},
                 {"color", MethodColor(axes)},
                 {"tooltip", tip}}}},
              {{"mark", {{"type", "line"}, {"point", true}, {"tooltip", true}}},
               {"encoding",
                {{"x", x}, {"y", y}, {"color", MethodColor(axes)}, {"tooltip", tip}}}}}}};
        h += page.Chart(spec);
        ++charts;
      }
      h += "</div>";
    }
    if (charts == 0) h += "<p>These results have a single noise level per robot.</p>";
    page.AddSection("noise", "Noise robustness", h);
  }

  // ----- heatmaps method x load
  void Heatmaps() {
    std::string h =
        "<p>The mean over seeds per method and load, one panel per noise level; the colour "
        "scale is logarithmic for errors. The colour scale spans the learned methods only: the "
        "bounds (feedback only and privileged, marked \u201c(bound)\u201d) are drawn grey with "
        "their value, never painted as the best. Hover a cell for its confidence interval.</p>";
    int charts = 0;
    for (const std::string& robot : axes.robots) {
      h += "<h3>" + Esc(robot) + "</h3>\n<div class=\"charts\">";
      for (const std::string& metric : MetricsOfRobot(r, robot)) {
        if (metric == "adaptation_censored" || metric == "settling_censored") continue;
        json values = json::array(), censored = json::array();
        bool positive = true;
        for (const auto& [k, g] : groups) {
          if (k.robot != robot) continue;
          const auto s = StatOf(g, metric);
          // a censored adaptation time is drawn grey with its "> T" / "k/n", never coloured
          if (metric == "adaptation_time") {
            if (const auto rec = CensoredAdaptation(g)) {
              censored.push_back(
                  {{"method", k.method},
                   {"load", k.load},
                   {"noise", k.noise},
                   {"recovered", RecoveredText(*rec)},
                   {"bound", data.IsBound(k.method)},
                   {"label", rec->k == 0 && rec->censored_at
                                 ? "> " + Num(*rec->censored_at, "%.2g")
                                 : std::to_string(rec->k) + "/" + std::to_string(rec->n)}});
              continue;
            }
          }
          if (!s) continue;
          if (s->mean <= 0) positive = false;
          values.push_back({{"method", k.method},
                            {"load", k.load},
                            {"noise", k.noise},
                            {"mean", s->mean},
                            {"lo", s->lo},
                            {"hi", s->hi},
                            {"n", s->n},
                            {"label", Num(s->mean, "%.2g")},
                            {"bound", data.IsBound(k.method)}});
        }
        if (values.empty() && censored.empty()) continue;
        std::vector<std::string> bound_methods;
        for (const std::string& m : axes.methods) {
          if (data.IsBound(m)) bound_methods.push_back(m);
        }
        std::string color_title = MetricAxis(metric);
        json color = Field("mean", "quantitative", "");
        color["scale"] = {{"scheme", LowerIsBetter(metric) ? "yelloworangered" : "blues"}};
        const bool log = positive && MetricLogScale(metric);
        std::optional<double> floor;
        if (log) {
          color["scale"]["type"] = "log";
          floor = LogFloor(values, {"mean"});
          if (floor) {
            color["scale"]["domainMin"] = *floor;
            color["scale"]["clamp"] = true;
            color_title += " (floor " + Num(*floor, "%.0e") + ")";
          }
        }
        color["title"] = color_title;
        // the text is white where the colour is dark: both schemes darken towards the top; the
        // scale spans the learned methods' values (the bounds are grey, outside it)
        double lo = std::numeric_limits<double>::infinity(), hi = -lo;
        double lo_value = lo, hi_value = -lo;
        auto pos = [&](double x) { return log ? std::log10(std::max(x, floor.value_or(x))) : x; };
        for (const json& v : values) {
          if (v.at("bound").get<bool>()) continue;
          const double x = v.at("mean").get<double>();
          lo = std::min(lo, pos(x));
          hi = std::max(hi, pos(x));
          lo_value = std::min(lo_value, floor ? std::max(x, *floor) : x);
          hi_value = std::max(hi_value, x);
        }
        if (lo_value <= hi_value) {
          color["scale"]["domain"] = {lo_value, hi_value};
          color["scale"]["clamp"] = true;
          color["scale"].erase("domainMin");
        }
        for (json& v : values) {
          const double t = hi > lo ? (pos(v.at("mean").get<double>()) - lo) / (hi - lo) : 0.0;
          v["ink"] = !v.at("bound").get<bool>() && t > 0.55 ? "white" : "black";
        }
        color["condition"] = {{"test", "datum.bound"}, {"value", "#e4e4e4"}};
        json spec = BaseSpec(robot + ": " + MetricTitle(metric), values);
        const json tip = Tooltip(
            {Field("method", "nominal"),
             Field("load", "nominal"),
             Field("noise", "nominal"),
             {{"field", "mean"}, {"type", "quantitative"}, {"format", ".4g"}},
             {{"field", "lo"}, {"type", "quantitative"}, {"title", "ci95 low"}, {"format", ".4g"}},
             {{"field", "hi"}, {"type", "quantitative"}, {"title", "ci95 high"}, {"format", ".4g"}},
             Field("n", "quantitative")});
        const json x = {{"field", "load"},
                        {"type", "nominal"},
                        {"sort", axes.loads},
                        {"title", "load"},
                        {"axis", {{"labelAngle", -30}, {"labelLimit", 160}}}};
        json y = {{"field", "method"},
                  {"type", "nominal"},
                  {"sort", axes.methods},
                  {"title", nullptr},
                  {"axis", {{"labelLimit", 260}}}};
        if (!bound_methods.empty()) {
          y["axis"]["labelExpr"] = "indexof(" + json(bound_methods).dump() +
                                   ", datum.value) >= 0 ? datum.value + ' (bound)' : datum.value";
        }
        color["legend"] = {{"format", ".2g"}};
        // one panel per noise level, side by side while they fit, wrapped beyond
        const int n_loads = static_cast<int>(std::max<std::size_t>(axes.loads.size(), 1));
        const int n_noises = static_cast<int>(std::max<std::size_t>(axes.noises.size(), 1));
        const int step = std::clamp((kPageWidth - 300) / (n_loads * n_noises), 40, 64);
        spec["facet"] = {
            {"field", "noise"}, {"type", "nominal"}, {"sort", axes.noises}, {"title", "noise"}};
        spec["columns"] = std::max(1, (kPageWidth - 300) / (step * n_loads + 40));
        json layers = {{{"transform", {{{"filter", "!datum.censored"}}}},
                        {"mark", {{"type", "rect"}, {"tooltip", true}}},
                        {"encoding", {{"x", x}, {"y", y}, {"color", color}, {"tooltip", tip}}}},
                       {{"mark", {{"type", "text"}, {"fontSize", 10}, {"tooltip", true}}},
                        {"encoding",
                         {{"x", x},
                          {"y", y},
                          {"text", {{"field", "label"}}},
                          {"color",
                           {{"condition", {{"test", "datum.ink === 'white'"}, {"value", "white"}}},
                            {"value", "black"}}},
                          {"tooltip", tip}}}}};
        if (!censored.empty()) {
          for (json& c : censored) {
            c["censored"] = true;
            c["ink"] = "black";
            values.push_back(c);
          }
          // under the text: a grey, hatched-looking cell that no colour scale reads
          layers.insert(layers.begin() + 1,
                        json{{"transform", {{{"filter", "datum.censored"}}}},
                             {"mark", {{"type", "rect"}, {"color", "#e6e6e6"}, {"tooltip", true}}},
                             {"encoding",
                              {{"x", x},
                               {"y", y},
                               {"tooltip", Tooltip({Field("method", "nominal"),
                                                    Field("load", "nominal"),
                                                    Field("noise", "nominal"),
                                                    {{"field", "recovered"},
                                                     {"type", "nominal"},
                                                     {"title", "censored"}}})}}}});
          h += "<p class=\"note\">" + Esc(robot) +
               ", adaptation time: grey cells are censored (some switch's error never returned "
               "within the band of its level before the switch), labelled &gt; T s when none "
               "recovered or k/n recovered; they are not coloured and never best.</p>";
        }
        spec["data"]["values"] = values;
        spec["spec"] = {{"width", {{"step", step}}}, {"height", {{"step", 24}}}, {"layer", layers}};
        h += page.Chart(spec);
        ++charts;
      }
      h += "</div>";
    }
    if (charts == 0) h += "<p>No metrics to draw.</p>";
    page.AddSection("heatmaps", "Heatmaps: method \u00d7 load", h);
  }

  // ----- estimated vs true context and load
  // `names` as a JavaScript array literal's items for a vega expression
  static std::string LabelList(const std::vector<std::string>& names) {
    std::string out;
    for (const std::string& n : names) {
      if (!out.empty()) out += ',';
      out += json(n).dump();
    }
    return out;
  }

  // the names of a cell's K models: the contexts (loads) they were matched to, else "model k"
  static std::vector<std::string> ModelNames(const json& cell, std::size_t k) {
    std::vector<std::string> out;
    const json ctx = cell.at("metrics").value("context", json());
    std::vector<std::string> names;
    if (ctx.is_object() && ctx.contains("names") && ctx.at("names").is_array())
      names = ctx.at("names").get<std::vector<std::string>>();
    const json matching = ctx.is_object() ? ctx.value("matching", json()) : json();
    for (std::size_t i = 0; i < k; ++i) {
      std::size_t c = i;
      if (matching.is_array() && i < matching.size() && matching[i].is_number_integer())
        c = matching[i].get<std::size_t>();
      out.push_back(c < names.size() ? std::to_string(i) + ": " + names[c]
                                     : "model " + std::to_string(i));
    }
    return out;
  }

  void Estimates() {
    std::string h =
        "<p>For the methods that estimate the context or the load: the estimate against the "
        "truth over the episode, one seed (the lowest) per method, robot, load and noise "
        "level: the true context dashed black, the estimate red; the posterior stacked per "
        "model. Context indices are the method's own model indices matched to the true "
        "contexts where the method reports a matching. Continuous estimates (a payload's mass, "
        "a link's inertial parameters): the lowest seed's estimate (red) against its truth "
        "(dashed), and beside it the error estimate - truth over all seeds (mean, min-max "
        "band).</p>";
    int charts = 0;
    // many groups with context series: the lowest noise level only
    int context_groups = 0;
    for (const auto& [k, v] : data.cells) {
      const json& s = v.front()->at("series");
      if (s.contains("estimated_context") || s.contains("posterior")) ++context_groups;
    }
    const bool lowest_only = context_groups > kMaxEstimateGroups && axes.noises.size() > 1;
    if (lowest_only) {
      h += "<p class=\"note\">Context estimates at the lowest noise level (" +
           Esc(axes.noises.front()) + ") only, " + std::to_string(context_groups) +
           " groups having them; the cell files hold the rest.</p>";
    }
    for (const std::string& robot : axes.robots) {
      for (const std::string& load : axes.loads) {
        for (const std::string& noise : axes.noises) {
          if (lowest_only && noise != axes.noises.front()) continue;
          for (const json* c : OnePerMethod(robot, load, noise)) {
            const json& s = c->at("series");
            if (!s.contains("t") || !s.at("t").is_array()) continue;
            const json& t = s.at("t");
            const std::string method = c->at("labels").at("method").get<std::string>();
            const std::string where = robot + ", " + method + ", " + load + ", noise " + noise;
            const json tip_t = {{"field", "t"}, {"type", "quantitative"}, {"format", ".3f"}};
            // estimated vs true context
            if (s.contains("estimated_context") && s.contains("context")) {
              json values = json::array();
              const std::size_t n =
                  std::min({t.size(), s.at("context").size(), s.at("estimated_context").size()});
              const std::size_t step = std::max<std::size_t>(1, n / (2 * kMaxSeriesPoints));
              const json ctx = c->at("metrics").value("context", json());
              const std::vector<std::string> names =
                  ctx.is_object() && ctx.contains("names") && ctx.at("names").is_array()
                      ? ctx.at("names").get<std::vector<std::string>>()
                      : std::vector<std::string>{};
              auto name = [&](const json& v) -> json {
                if (!v.is_number_integer()) return nullptr;
                const long long i = v.get<long long>();
                return i >= 0 && i < static_cast<long long>(names.size()) ? json(names[i])
                                                                          : json(nullptr);
              };
              for (std::size_t i = 0; i < n; i += step) {
                values.push_back({{"t", t[i]},
                                  {"which", "true"},
                                  {"context", s.at("context")[i]},
                                  {"load", name(s.at("context")[i])}});
                values.push_back({{"t", t[i]},
                                  {"which", "estimated"},
                                  {"context", s.at("estimated_context")[i]},
                                  {"load", name(s.at("estimated_context")[i])}});
              }
              json spec = BaseSpec(where + ": context", values);
              spec["mark"] = {{"type", "line"},
                              {"interpolate", "step-after"},
                              {"point", {{"size", 6}, {"opacity", 0}}},
                              {"tooltip", true}};
              spec["encoding"] = {
                  {"x", Field("t", "quantitative", "time [s]")},
                  {"y",
                   {{"field", "context"},
                    {"type", "quantitative"},
                    {"title", "context"},
                    {"axis",
                     {{"tickMinStep", 1},
                      {"labelExpr", names.empty() ? json("datum.label")
                                                  : json("[" + LabelList(names) +
                                                         "][datum.value] || datum.label")},
                      {"labelLimit", 200}}}}},
                  {"color",
                   {{"field", "which"},
                    {"type", "nominal"},
                    {"title", nullptr},
                    {"scale",
                     {{"domain", {"true", "estimated"}}, {"range", {"#444", "#e45756"}}}}}},
                  {"strokeDash",
                   {{"field", "which"},
                    {"type", "nominal"},
                    {"title", nullptr},
                    {"scale", {{"domain", {"true", "estimated"}}, {"range", {{4, 3}, {1, 0}}}}}}},
                  {"tooltip",
                   Tooltip({tip_t, Field("which", "nominal"), Field("context", "quantitative"),
                            Field("load", "nominal")})}};
              spec["width"] = 600;
              spec["height"] = 130;
              h += page.Chart(spec);
              ++charts;
            }
            // posterior over the models (per time a vector of K probabilities)
            if (s.contains("posterior") && s.at("posterior").is_array() &&
                s.at("posterior").size() == t.size() && !t.empty() &&
                s.at("posterior")[0].is_array()) {
              json values = json::array();
              const std::size_t step = std::max<std::size_t>(1, t.size() / kMaxSeriesPoints);
              const std::vector<std::string> names = ModelNames(*c, s.at("posterior")[0].size());
              for (std::size_t i = 0; i < t.size(); i += step) {
                const json& p = s.at("posterior")[i];
                for (std::size_t k = 0; k < p.size() && k < names.size(); ++k) {
                  if (p[k].is_number())
                    values.push_back({{"t", t[i]}, {"model", names[k]}, {"p", p[k]}});
                }
              }
              json spec = BaseSpec(where + ": posterior over the models", values);
              spec["mark"] = {{"type", "area"}, {"tooltip", true}};
              spec["encoding"] = {
                  {"x", Field("t", "quantitative", "time [s]")},
                  {"y",
                   {{"field", "p"},
                    {"type", "quantitative"},
                    {"stack", "zero"},
                    {"title", "probability"},
                    {"scale", {{"domain", {0, 1}}}}}},
                  {"color",
                   {{"field", "model"},
                    {"type", "nominal"},
                    {"title", "model of"},
                    {"sort", names},
                    {"legend", {{"labelLimit", 300}}}}},
                  {"tooltip",
                   Tooltip({tip_t,
                            Field("model", "nominal"),
                            {{"field", "p"}, {"type", "quantitative"}, {"format", ".3f"}}})}};
              spec["width"] = 600;
              spec["height"] = 110;
              h += page.Chart(spec);
              ++charts;
            }
          }
        }
      }
    }
    charts += ContinuousEstimates(&h);
    charts += Confusions(&h);
    charts += Separations(&h);
    const int tables = Identifiability(&h);
    if (charts == 0 && tables == 0) {
      h += "<p>No method in these results reports a context or load estimate (series "
           "<code>estimated_context</code>, <code>posterior</code>, <code>estimates</code>).</p>";
    }
    page.AddSection("estimates", "Estimated vs true context and load", h);
  }

  // load identification (metrics.method.identifiability of the load-estimation methods): per
  // robot and method, each parameter's class on the analytic regressor over the desired
  // trajectory and on the regressor the method used over the episode (how many seeds agree),
  // the singular values, and the reference models' own nMSE; returns the number of tables
  int Identifiability(std::string* h) {
    int tables = 0;
    for (const std::string& robot : axes.robots) {
      std::map<std::string, std::vector<const json*>> by_method;
      for (const json* c : CellsOf(robot)) {
        if (!Finished(*c) || !c->at("metrics").contains("method")) continue;
        const json& m = c->at("metrics").at("method");
        if (!m.is_object() || !m.contains("identifiability")) continue;
        by_method[c->at("labels").at("method").get<std::string>()].push_back(c);
      }
      for (const auto& [method, cells] : by_method) {
        const json& first = cells.front()->at("metrics").at("method");
        const json& analytic = first.at("identifiability").at("analytic");
        // classes on the method's regressor: per parameter, the counts of each class over cells
        std::map<std::string, std::map<std::string, int>> estimated;
        for (const json* c : cells) {
          const json& e = c->at("metrics").at("method").at("identifiability").at("estimated");
          for (const auto& [param, cls] : e.at("classes").items()) {
            ++estimated[param][cls.get<std::string>()];
          }
        }
        *h += "<h3>" + Esc(robot) + ", <code>" + Esc(method) +
              "</code>: identifiability of link <code>" +
              Esc(first.value("link", std::string("?"))) + "</code></h3>\n";
        *h += TableOpen({Th("parameter", true), Th("analytic regressor (desired trajectory)", true),
                         Th("the method's regressor over the episode (cells)", true)},
                        "identifiability");
        std::set<std::string> params;
        for (const auto& [param, cls] : analytic.at("classes").items()) params.insert(param);
        for (const auto& [param, counts] : estimated) params.insert(param);
        for (const std::string& param : params) {
          std::string est;
          if (estimated.count(param) != 0) {
            for (const auto& [cls, n] : estimated.at(param)) {
              est += (est.empty() ? "" : ", ") + cls + " (" + std::to_string(n) + "/" +
                     std::to_string(cells.size()) + ")";
            }
          }
          const std::string an = analytic.at("classes").contains(param)
                                     ? analytic.at("classes").at(param).get<std::string>()
                                     : std::string("\u2013");
          *h += "<tr data-param=\"" + Esc(param) + "\">" + TdL("<code>" + Esc(param) + "</code>") +
                TdL(Esc(an)) + TdL(est.empty() ? "not estimated" : Esc(est)) + "</tr>\n";
        }
        *h += kTableClose;
        auto values = [](const json& v) {
          std::string out;
          for (const json& x : v) out += (out.empty() ? "" : ", ") + Num(x.get<double>());
          return out;
        };
        *h +=
            "<p class=\"note\">Singular values of the column-normalised stacked regressor: "
            "analytic (rank " +
            std::to_string(analytic.value("rank", 0)) + ") " +
            values(analytic.at("singular_values")) + "; the method's regressor, lowest seed: " +
            values(first.at("identifiability").at("estimated").at("singular_values")) + ".";
        // the share of test steps whose body estimate is physically consistent, over the cells
        {
          double sum = 0.0;
          int n = 0;
          for (const json* c : cells) {
            const json& sm = c->at("metrics").value("summary", json::object());
            if (sm.contains("physically_consistent") &&
                sm.at("physically_consistent").is_number()) {
              sum += sm.at("physically_consistent").get<double>();
              ++n;
            }
          }
          if (n > 0) {
            *h +=
                " Physically consistent estimates (<code>physically_consistent</code>, the "
                "share of test steps whose estimated body is a physical one, mean over " +
                std::to_string(n) + " cells): <span data-metric=\"physically_consistent\">" +
                Num(sum / n) + "</span>.";
          }
        }
        if (first.contains("references") && first.at("references").is_array()) {
          std::string refs;
          for (const json& ref : first.at("references")) {
            if (!ref.contains("nmse")) continue;
            double sum = 0.0;
            int n = 0;
            for (const json* c : cells) {
              for (const json& rc : c->at("metrics").at("method").at("references")) {
                if (rc.at("name") == ref.at("name") && rc.contains("nmse")) {
                  sum += rc.at("nmse").get<double>();
                  ++n;
                }
              }
            }
            if (n > 0) {
              refs += (refs.empty() ? "" : ", ") + Esc(ref.at("name").get<std::string>()) + " " +
                      Num(sum / n);
            }
          }
          if (!refs.empty()) {
            *h +=
                " Reference models' own nMSE (held-out samples of their phase's last period, mean "
                "over "
                "cells): " +
                refs + ".";
          }
        }
        *h += "</p>\n";
        ++tables;
      }
    }
    return tables;
  }

  // continuous estimates (series.estimates) of every method that reports them: per group and
  // quantity, the lowest seed's estimate against its truth, and the error estimate - truth
  // over the seeds (mean, min-max band); returns the number of charts
  // at most this many groups get continuous-estimate charts (two per estimated quantity):
  // beyond, the lowest noise level only, then the first in sweep order, the rest said
  static constexpr int kMaxEstimateGroups = 12;

  int ContinuousEstimates(std::string* h) {
    int charts = 0, n_groups = 0, lowest_groups = 0;
    for (const auto& [k, v] : data.cells) {
      if (EstimatingCells(k.robot, k.method, k.load, k.noise).empty()) continue;
      ++n_groups;
      if (!axes.noises.empty() && k.noise == axes.noises.front()) ++lowest_groups;
    }
    const bool lowest_only = n_groups > kMaxEstimateGroups && axes.noises.size() > 1;
    const int shown = std::min(lowest_only ? lowest_groups : n_groups, kMaxEstimateGroups);
    if (shown < n_groups) {
      *h += "<p class=\"note\">Continuous estimates of " + std::to_string(shown) + " of the " +
            std::to_string(n_groups) + " groups that have them" +
            (lowest_only ? " (at the lowest noise level, " + Esc(axes.noises.front()) + ")" : "") +
            ", so that the page stays light; every cell file holds its estimates "
            "(<code>series.estimates</code>), linked from the summary.</p>";
    }
    int drawn = 0;
    for (const std::string& robot : axes.robots) {
      for (const std::string& load : axes.loads) {
        for (const std::string& noise : axes.noises) {
          if (lowest_only && noise != axes.noises.front()) continue;
          for (const std::string& method : axes.methods) {
            const std::vector<const json*> cells = EstimatingCells(robot, method, load, noise);
            if (cells.empty()) continue;
            if (++drawn > kMaxEstimateGroups) return charts;
            const std::string where = robot + ", " + method + ", " + load + ", noise " + noise;
            *h += "<h3>" + Esc(where) + ": continuous estimates</h3>\n<div class=\"charts\">";
            for (const auto& [name, e0] : cells.front()->at("series").at("estimates").items()) {
              if (!e0.is_object() || !e0.contains("estimate")) continue;
              *h += page.Chart(EstimateChart(name, *cells.front()));
              ++charts;
              if (!e0.contains("truth") || !e0.at("truth").is_array()) continue;
              *h += page.Chart(EstimateErrorChart(name, cells));
              ++charts;
            }
            *h += "</div>";
          }
        }
      }
    }
    return charts;
  }

  // the finished cells of a group whose series hold continuous estimates, by seed
  std::vector<const json*> EstimatingCells(const std::string& robot, const std::string& method,
                                           const std::string& load,
                                           const std::string& noise) const {
    std::vector<const json*> cells;
    for (const json& c : r.cells) {
      const GroupKey k = KeyOfCell(c);
      if (k.robot != robot || k.load != load || k.noise != noise || k.method != method ||
          !Finished(c) || !c.at("series").contains("estimates") ||
          !c.at("series").at("estimates").is_object()) {
        continue;
      }
      cells.push_back(&c);
    }
    std::sort(cells.begin(), cells.end(), [](const json* a, const json* b) {
      return a->at("seed").get<long long>() < b->at("seed").get<long long>();
    });
    return cells;
  }

  // the series points of a cell shown in a chart: every step-th of the first n
  static std::size_t PointStep(std::size_t n) {
    return std::max<std::size_t>(1, n / kMaxSeriesPoints);
  }

  // one cell's estimate `name` against its truth over the episode
  static json EstimateChart(const std::string& name, const json& cell) {
    const json& s = cell.at("series");
    const json& e = s.at("estimates").at(name);
    const json& t = s.at("t");
    const std::string unit = e.value("unit", std::string());
    const bool has_truth = e.contains("truth") && e.at("truth").is_array();
    json values = json::array();
    const std::size_t n = std::min(t.size(), e.at("estimate").size());
    for (std::size_t i = 0; i < n; i += PointStep(n)) {
      values.push_back({{"t", t[i]}, {"which", "estimate"}, {"value", e.at("estimate")[i]}});
      if (has_truth && i < e.at("truth").size()) {
        values.push_back({{"t", t[i]}, {"which", "truth"}, {"value", e.at("truth")[i]}});
      }
    }
    const json tip_t = {{"field", "t"}, {"type", "quantitative"}, {"format", ".3f"}};
    json spec = BaseSpec(name + " (seed " + cell.at("seed").dump() + ")", values);
    spec["mark"] = {{"type", "line"}, {"interpolate", "step-after"}, {"tooltip", true}};
    spec["encoding"] = {
        {"x", Field("t", "quantitative", "time [s]")},
        {"y", Field("value", "quantitative", name + (unit.empty() ? "" : " [" + unit + "]"))},
        {"color",
         {{"field", "which"},
          {"type", "nominal"},
          {"title", nullptr},
          {"scale", {{"domain", {"truth", "estimate"}}, {"range", {"#444", "#e45756"}}}}}},
        {"strokeDash", {{"field", "which"}, {"type", "nominal"}, {"title", nullptr}}},
        {"tooltip", Tooltip({tip_t,
                             Field("which", "nominal"),
                             {{"field", "value"}, {"type", "quantitative"}, {"format", ".4g"}}})}};
    spec["width"] = 360;
    spec["height"] = 140;
    return spec;
  }

  // the error estimate - truth of `name` over the seeds (mean, min-max band), at the lowest
  // seed's series points
  static json EstimateErrorChart(const std::string& name, const std::vector<const json*>& cells) {
    const json& first = cells.front()->at("series");
    const json& t = first.at("t");
    const std::string unit = first.at("estimates").at(name).value("unit", std::string());
    const std::size_t n = std::min(t.size(), first.at("estimates").at(name).at("estimate").size());
    json band = json::array();
    for (std::size_t i = 0; i < n; i += PointStep(n)) {
      double sum = 0.0, lo = std::numeric_limits<double>::infinity(), hi = -lo;
      int seeds = 0;
      for (const json* c : cells) {
        const json& s = c->at("series");
        if (!s.at("estimates").contains(name)) continue;
        const json& e = s.at("estimates").at(name);
        if (!e.contains("truth") || !e.at("truth").is_array() || i >= e.at("truth").size() ||
            i >= e.at("estimate").size() || !e.at("truth")[i].is_number() ||
            !e.at("estimate")[i].is_number()) {
          continue;
        }
        const double err = e.at("estimate")[i].get<double>() - e.at("truth")[i].get<double>();
        sum += err;
        lo = std::min(lo, err);
        hi = std::max(hi, err);
        ++seeds;
      }
      if (seeds == 0) continue;
      band.push_back(
          {{"t", t[i]}, {"mean", sum / seeds}, {"min", lo}, {"max", hi}, {"seeds", seeds}});
    }
    json spec =
        BaseSpec(name + ": estimate - truth over " + std::to_string(cells.size()) + " seeds", band);
    const json x = Field("t", "quantitative", "time [s]");
    const json tip = Tooltip({{{"field", "t"}, {"type", "quantitative"}, {"format", ".3f"}},
                              {{"field", "mean"}, {"type", "quantitative"}, {"format", ".4g"}},
                              {{"field", "min"}, {"type", "quantitative"}, {"format", ".4g"}},
                              {{"field", "max"}, {"type", "quantitative"}, {"format", ".4g"}},
                              Field("seeds", "quantitative")});
    spec["layer"] = {
        {{"mark", {{"type", "area"}, {"opacity", 0.25}, {"color", "#e45756"}}},
         {"encoding",
          {{"x", x},
           {"y", Field("min", "quantitative", "error" + (unit.empty() ? "" : " [" + unit + "]"))},
           {"y2", {{"field", "max"}}}}}},
        {{"mark", {{"type", "line"}, {"color", "#e45756"}, {"tooltip", true}}},
         {"encoding", {{"x", x}, {"y", Field("mean", "quantitative")}, {"tooltip", tip}}}}};
    spec["width"] = 360;
    spec["height"] = 140;
    return spec;
  }

  // confusion matrices of the context estimates (online, smoothed, Viterbi), summed over the
  // seeds of each group, one chart per group; returns the number of charts
  int Confusions(std::string* h) {
    struct Sum {
      std::vector<std::string> names;
      std::map<std::string, std::vector<std::vector<double>>> counts;  // estimate -> K x K
      int seeds = 0;
    };
    std::map<GroupKey, Sum> sums;
    for (const json& c : r.cells) {
      if (!Finished(c) || !c.at("metrics").is_object()) continue;
      const json& ctx = c.at("metrics").value("context", json(nullptr));
      if (!ctx.is_object() || !ctx.contains("confusion") || !ctx.contains("names")) continue;
      const std::vector<std::string> names = ctx.at("names").get<std::vector<std::string>>();
      Sum& s = sums[KeyOfCell(c)];
      if (s.seeds > 0 && s.names != names) continue;  // a different context list: not summable
      s.names = names;
      ++s.seeds;
      auto offline = [&](const char* key) -> const json* {
        return ctx.contains(key) && ctx.at(key).is_object() && ctx.at(key).contains("confusion")
                   ? &ctx.at(key).at("confusion")
                   : nullptr;
      };
      const std::pair<const char*, const json*> estimates[] = {{"online", &ctx.at("confusion")},
                                                               {"smoothed", offline("smoothed")},
                                                               {"Viterbi", offline("viterbi")}};
      for (const auto& [which, m] : estimates) {
        if (m == nullptr || !m->is_array() || m->size() != names.size()) continue;
        auto& acc = s.counts[which];
        acc.resize(names.size(), std::vector<double>(names.size(), 0.0));
        for (std::size_t i = 0; i < names.size(); ++i) {
          for (std::size_t j = 0; j < names.size() && j < m->at(i).size(); ++j)
            acc[i][j] += m->at(i)[j].get<double>();
        }
      }
    }
    if (sums.empty()) return 0;
    *h +=
        "<h3>Confusion matrices</h3><p>Per group, the samples of each true context (rows) by "
        "the context the method estimated (columns), summed over the seeds; the colour and the "
        "number are the share of the row.</p>\n<div class=\"charts\">";
    int charts = 0;
    for (const auto& [k, s] : sums) {
      json values = json::array();
      std::vector<std::string> panels;
      for (const char* which : {"online", "smoothed", "Viterbi"}) {
        if (s.counts.count(which) == 0) continue;
        panels.push_back(which);
        const auto& m = s.counts.at(which);
        for (std::size_t i = 0; i < m.size(); ++i) {
          double row = 0.0;
          for (double x : m[i]) row += x;
          for (std::size_t j = 0; j < m[i].size(); ++j) {
            values.push_back({{"estimate", which},
                              {"true", s.names[i]},
                              {"estimated", s.names[j]},
                              {"samples", m[i][j]},
                              {"share", row > 0.0 ? m[i][j] / row : 0.0}});
          }
        }
      }
      json spec = BaseSpec(k.robot + ", " + k.method + ", " + k.load + ", noise " + k.noise +
                               ": confusion (" + std::to_string(s.seeds) +
                               (s.seeds == 1 ? " seed)" : " seeds)"),
                           values);
      const json tip =
          Tooltip({Field("estimate", "nominal"),
                   Field("true", "nominal"),
                   Field("estimated", "nominal"),
                   {{"field", "samples"}, {"type", "quantitative"}, {"format", ",.0f"}},
                   {{"field", "share"}, {"type", "quantitative"}, {"format", ".1%"}}});
      const json x = {{"field", "estimated"},
                      {"type", "nominal"},
                      {"sort", s.names},
                      {"title", "estimated context"}};
      const json y = {
          {"field", "true"}, {"type", "nominal"}, {"sort", s.names}, {"title", "true context"}};
      spec["facet"] = {
          {"column",
           {{"field", "estimate"}, {"type", "nominal"}, {"sort", panels}, {"title", nullptr}}}};
      spec["spec"] = {
          {"width", 40.0 * s.names.size() + 40},
          {"height", 28.0 * s.names.size()},
          {"layer",
           {{{"mark", {{"type", "rect"}, {"tooltip", true}}},
             {"encoding",
              {{"x", x},
               {"y", y},
               {"color",
                {{"field", "share"},
                 {"type", "quantitative"},
                 {"title", "share of the row"},
                 {"scale", {{"domain", {0, 1}}, {"scheme", "blues"}}}}},
               {"tooltip", tip}}}},
            {{"mark", {{"type", "text"}, {"fontSize", 10}, {"tooltip", true}}},
             {"encoding",
              {{"x", x},
               {"y", y},
               {"text", {{"field", "share"}, {"type", "quantitative"}, {"format", ".0%"}}},
               {"color",
                {{"condition", {{"test", "datum.share > 0.6"}, {"value", "white"}}},
                 {"value", "#222"}}},
               {"tooltip", tip}}}}}}};
      *h += page.Chart(spec);
      ++charts;
    }
    *h += "</div>";
    return charts;
  }

  // separation accuracy per EM iteration (0: the initial labels), mean and min-max over the
  // seeds, one chart per robot; returns the number of charts
  int Separations(std::string* h) {
    int charts = 0;
    for (const std::string& robot : axes.robots) {
      std::map<std::tuple<std::string, std::string, std::string, int>, std::vector<double>> acc;
      for (const json* c : CellsOf(robot)) {
        if (!Finished(*c) || !c->at("metrics").is_object()) continue;
        const json& sep = c->at("metrics").value("separation", json(nullptr));
        if (!sep.is_object() || !sep.contains("accuracy") || !sep.at("accuracy").is_array())
          continue;
        const GroupKey k = KeyOfCell(*c);
        const json& a = sep.at("accuracy");
        for (std::size_t i = 0; i < a.size(); ++i) {
          if (a[i].is_number())
            acc[{k.method, k.load, k.noise, static_cast<int>(i)}].push_back(a[i].get<double>());
        }
      }
      if (acc.empty()) continue;
      json values = json::array();
      for (const auto& [key, v] : acc) {
        const auto& [method, load, noise, iteration] = key;
        values.push_back(SeedPoint(method, load, noise, iteration, v));
      }
      if (charts == 0) {
        *h +=
            "<h3>EM separation</h3><p>The share of the unlabeled samples assigned to their true "
            "context (best matching of models to contexts) after each EM iteration, 0 being the "
            "random initial labels: the mean over seeds, the band from their minimum to "
            "maximum.</p>";
      }
      const json y = {{"field", "mean"},
                      {"type", "quantitative"},
                      {"title", "separation accuracy"},
                      {"scale", {{"domain", {0.4, 1}}}}};
      const json spec =
          SeedBandChart(BaseSpec(robot + ": separation accuracy per EM iteration", values), axes,
                        "EM iteration", y, Field("min", "quantitative"), ".3f", 260, 170);
      *h += page.Chart(spec);
      ++charts;
    }
    return charts;
  }

  // ----- snapshots
  void Snapshots(std::vector<std::string>* problems) {
    std::string h;
    int images = 0;
    for (const json& c : r.cells) {
      const bool has = (c.contains("snapshots") && !c.at("snapshots").empty()) ||
                       (c.contains("filmstrip") && c.at("filmstrip").is_string());
      if (!has) continue;
      const GroupKey k = KeyOfCell(c);
      h += "<h3>" +
           Esc(k.robot + ", " + k.method + ", " + k.load + ", noise " + k.noise + ", seed " +
               c.at("seed").dump()) +
           " <span class=\"legend-key\">" + Esc(c.at("id").get<std::string>()) + "</span></h3>\n";
      if (c.contains("snapshots")) {
        h += "<div class=\"snapshots\">";
        for (const json& s : c.at("snapshots")) {
          const std::string file = s.at("file").get<std::string>();
          if (!SnapshotUsable(file, problems)) continue;
          std::string cap = Esc(s.value("label", std::string("")));
          if (s.contains("t") && s.at("t").is_number())
            cap += ", t = " + Num(s.at("t").get<double>(), "%.2f") + " s";
          if (s.contains("iteration") && s.at("iteration").is_number())
            cap += ", iteration " + s.at("iteration").dump();
          h += "<figure><img src=\"" + Esc(file) + "\" alt=\"" + cap + "\"><figcaption>" + cap +
               "</figcaption></figure>";
          ++images;
        }
        h += "</div>\n";
      }
      if (c.contains("filmstrip") && c.at("filmstrip").is_string()) {
        const std::string file = c.at("filmstrip").get<std::string>();
        if (SnapshotUsable(file, problems)) {
          h += "<figure class=\"filmstrip\"><img src=\"" + Esc(file) +
               "\" alt=\"filmstrip\"><figcaption>filmstrip</figcaption></figure>\n";
          ++images;
        }
      }
    }
    if (images == 0) {
      h = "<p>No snapshots in these results (the sweep selects the cells that are rendered; "
          "<code>adaptbench run --no-render</code> skips them).</p>" +
          h;
    }
    page.AddSection("snapshots", "Arm snapshots", h);
  }

  // a snapshot path must stay inside the results directory and exist
  bool SnapshotUsable(const std::string& file, std::vector<std::string>* problems) const {
    const fs::path p(file);
    bool inside = p.is_relative() && !file.empty();
    for (const fs::path& part : p) {
      if (part == "..") inside = false;
    }
    if (!inside) {
      problems->push_back(file + ": snapshot path outside the results directory");
      return false;
    }
    if (!fs::is_regular_file(r.dir / p)) {
      problems->push_back((r.dir / p).string() + ": snapshot file missing");
      return false;
    }
    return true;
  }

  // ----- failures, diverged and unreadable cells
  void Failures(const std::vector<std::string>& snapshot_problems) {
    std::string h;
    std::vector<const json*> bad;
    for (const json& c : r.cells) {
      if (c.at("status") != "ok") bad.push_back(&c);
    }
    if (bad.empty() && r.unreadable.empty() && r.not_run.empty() && snapshot_problems.empty()) {
      h += "<p>Every cell finished (status ok); none diverged, failed or was unreadable.</p>";
    }
    if (!bad.empty()) {
      h += "<p>" + std::to_string(bad.size()) +
           " cells diverged or failed. Diverged cells count as finished in the summary; failed "
           "cells are left out of it.</p>" +
           TableOpen({Th("status", true), Th("robot", true), Th("method", true), Th("load", true),
                      Th("noise", true), Th("seed"), Th("diverged at [s]"), Th("error", true),
                      Th("cell", true)},
                     "sortable failures");
      for (const json* c : bad) {
        const GroupKey k = KeyOfCell(*c);
        const auto at = OptNumber(c->at("metrics").value("diverged_at", json()));
        h +=
            "<tr class=\"" + Esc(c->at("status").get<std::string>()) + "\">" +
            TdL(Tag(c->at("status").get<std::string>())) + TdL(Esc(k.robot)) + TdW(Esc(k.method)) +
            TdW(Esc(k.load)) + TdL(Esc(k.noise)) + "<td>" + c->at("seed").dump() + "</td><td>" +
            (at ? Num(*at, "%.3f") : "\u2013") + "</td>" +
            TdW(Esc(c->at("error").is_string() ? c->at("error").get<std::string>() : "")) +
            TdL("<a href=\"" + Esc(data.cells_href + c->at("id").get<std::string>()) +
                ".json\"><code>cells/" + Esc(c->at("id").get<std::string>()) + ".json</code></a>") +
            "</tr>\n";
      }
      h += kTableClose;
    }
    if (!r.unreadable.empty()) {
      h += "<p class=\"note bad\">" + std::to_string(r.unreadable.size()) +
           " cell files could not be used (listed here, left out of every table and chart "
           "above; <code>summary.json</code> may still count them).</p>" +
           TableOpen({Th("", true), Th("file", true), Th("problem", true)}, "sortable unreadable");
      for (const UnreadableCell& u : r.unreadable) {
        h += "<tr>" + TdL(Tag("invalid")) + TdL("<code>" + Esc(u.file) + "</code>") +
             TdW(Esc(u.error)) + "</tr>\n";
      }
      h += kTableClose;
    }
    if (!r.not_run.empty()) {
      h += "<p class=\"note warn\">" + std::to_string(r.not_run.size()) +
           " cells were not run: the run was interrupted before it reached them "
           "(<code>--resume</code> runs them).</p>" +
           TableOpen({Th("robot", true), Th("method", true), Th("load", true), Th("noise", true),
                      Th("seed"), Th("cell", true)},
                     "sortable not-run");
      std::map<std::string, const json*> grid;
      if (r.sweep.is_object() && r.sweep.contains("grid")) {
        for (const json& g : r.sweep.at("grid")) grid[g.value("id", std::string())] = &g;
      }
      for (const std::string& id : r.not_run) {
        const auto it = grid.find(id);
        auto field = [&](const char* key) {
          return it == grid.end() ? std::string() : it->second->value(key, std::string());
        };
        const std::string seed =
            it != grid.end() && it->second->contains("seed") ? it->second->at("seed").dump() : "";
        h += "<tr>" + TdL(Esc(field("robot"))) + TdW(Esc(field("method"))) +
             TdW(Esc(field("load"))) + TdL(Esc(field("noise"))) + "<td>" + Esc(seed) + "</td>" +
             TdL("<code>cells/" + Esc(id) + ".json</code>") + "</tr>\n";
      }
      h += kTableClose;
    }
    if (!snapshot_problems.empty()) {
      h += "<p class=\"note warn\">Snapshots that could not be shown:</p><ul>";
      for (const std::string& p : snapshot_problems) h += "<li><code>" + Esc(p) + "</code></li>";
      h += "</ul>";
    }
    page.AddSection("failures", "Failures, divergences and unreadable cells", h);
  }

  // ----- run metadata
  void Metadata() {
    std::map<std::string, std::map<std::string, int>> seen;  // field -> value -> cells
    double total = 0.0;
    std::string first, last;
    for (const json& c : r.cells) {
      const json& m = c.at("meta");
      std::string commit = m.at("git").contains("commit") && m.at("git").at("commit").is_string()
                               ? m.at("git").at("commit").get<std::string>()
                               : "unknown";
      if (m.at("git").value("dirty", json(false)) == true) commit += " (with uncommitted changes)";
      seen["commit"][commit] += 1;
      seen["adaptbench"][m.at("adaptbench_version").get<std::string>()] += 1;
      seen["compiler"][m.at("compiler").get<std::string>()] += 1;
      seen["build type"][m.at("build_type").get<std::string>()] += 1;
      seen["flags"][m.at("cxx_flags").get<std::string>()] += 1;
      seen["host"][m.at("host").is_string() ? m.at("host").get<std::string>() : "unknown"] += 1;
      seen["cpu"][m.contains("cpu") && m.at("cpu").is_string() ? m.at("cpu").get<std::string>()
                                                               : "unknown"] += 1;
      if (m.contains("hardware_threads"))
        seen["hardware threads"][m.at("hardware_threads").dump()] += 1;
      total += m.at("duration_s").get<double>();
      const std::string st = m.at("start_time").get<std::string>();
      if (first.empty() || st < first) first = st;
      if (last.empty() || st > last) last = st;
    }
    std::string h = "<dl class=\"meta\">";
    for (const char* field : {"commit", "adaptbench", "compiler", "build type", "flags", "host",
                              "cpu", "hardware threads"}) {
      if (seen.count(field) == 0) continue;
      std::string v;
      for (const auto& [value, n] : seen.at(field)) {
        if (!v.empty()) v += "<br>";
        v += "<code>" + Esc(value) + "</code>";
        if (seen.at(field).size() > 1) v += " (" + std::to_string(n) + " cells)";
      }
      h += "<dt>" + Esc(field) + "</dt><dd>" + v + "</dd>";
    }
    h += "<dt>cells started</dt><dd>" + Esc(first) + " \u2013 " + Esc(last) + " (UTC)</dd>";
    h += "<dt>cell wall time</dt><dd>" + Num(total, "%.1f") + " s in all</dd>";
    if (r.sweep.is_object() && r.sweep.contains("file") && r.sweep.at("file").is_string()) {
      h += "<dt>sweep file</dt><dd><code>" + Esc(r.sweep.at("file").get<std::string>()) +
           "</code></dd>";
    }
    if (r.summary.contains("sweep_id") && r.summary.at("sweep_id").is_string()) {
      h += "<dt>sweep id</dt><dd><code>" + Esc(r.summary.at("sweep_id").get<std::string>()) +
           "</code></dd>";
    }
    h += "</dl>\n";
    if (seen.count("commit") && seen.at("commit").size() > 1) {
      h += "<p class=\"note warn\">The cells come from different commits.</p>";
    }
    // durations per robot and method
    std::map<std::pair<std::string, std::string>, std::vector<double>> dur, rate;
    for (const json& c : r.cells) {
      const GroupKey k = KeyOfCell(c);
      dur[{k.robot, k.method}].push_back(c.at("meta").at("duration_s").get<double>());
      if (const auto x = OptNumber(c.at("timing").value("sim_per_wall", json())))
        rate[{k.robot, k.method}].push_back(*x);
    }
    h += TableOpen({Th("robot", true), Th("method", true), Th("cells"), Th("mean wall time [s]"),
                    Th("max wall time [s]"), Th("total [s]"), Th("simulated s per wall s")},
                   "sortable durations");
    for (const std::string& robot : axes.robots) {
      for (const std::string& method : axes.methods) {
        const auto it = dur.find({robot, method});
        if (it == dur.end()) continue;
        double sum = 0.0;
        for (double x : it->second) sum += x;
        double rsum = 0.0;
        const auto& rv = rate[{robot, method}];
        for (double x : rv) rsum += x;
        h += "<tr>" + TdL(Esc(robot)) + TdW(Esc(method)) + "<td>" +
             std::to_string(it->second.size()) + "</td><td>" + Num(sum / it->second.size()) +
             "</td><td>" + Num(*std::max_element(it->second.begin(), it->second.end())) +
             "</td><td>" + Num(sum, "%.1f") + "</td><td>" +
             (rv.empty() ? "\u2013" : Num(rsum / rv.size())) + "</td></tr>\n";
      }
    }
    h += kTableClose;
    page.AddSection("metadata", "Run metadata", h);
  }

  // ----- comparison with a baseline: the gate of `adaptbench compare` (stats/gate.h) on the
  // cells' per-seed values, paired by seed when the configurations match
  struct BaselineSide {
    std::map<std::uint64_t, const json*> by_seed;  // the cells of a group
  };
  static std::map<GroupKey, BaselineSide> BaselineCells(const Results& res) {
    std::map<GroupKey, BaselineSide> m;
    for (const json& c : res.cells) m[KeyOfCell(c)].by_seed[c.at("seed").get<std::uint64_t>()] = &c;
    return m;
  }
  // the finite summary scalars of an ok cell (results::CellScalars' rule)
  static std::map<std::string, double> BaselineScalars(const json& cell) {
    std::map<std::string, double> out;
    if (cell.at("status") != "ok" || !cell.at("metrics").contains("summary")) return out;
    for (const auto& [name, v] : cell.at("metrics").at("summary").items()) {
      if (v.is_number() && std::isfinite(v.get<double>())) out[name] = v.get<double>();
    }
    return out;
  }
  static stats::Direction GateDirection(const std::string& metric) {
    switch (results::MetricDirection(metric)) {
      case results::Direction::kLowerBetter:
        return stats::Direction::kLowerBetter;
      case results::Direction::kHigherBetter:
        return stats::Direction::kHigherBetter;
      case results::Direction::kNone:
        break;
    }
    return stats::Direction::kUnknown;
  }

  void Baseline() {
    const auto ours = BaselineCells(r);
    const auto theirs = BaselineCells(*base);
    const stats::GateOptions gate{kAlpha, kBaselineMinEffect, false};
    std::string h =
        "<p>Every metric of every group (robot, method, load, noise) present in both result "
        "sets: this run beside the baseline <code>" +
        Esc(base->dir.string()) + "</code>" +
        (base->sweep_name.empty() ? std::string() : " (sweep " + Esc(base->sweep_name) + ")") +
        ", decided by the gate of <code>adaptbench compare</code> on the cells' per-seed values "
        "(the finished cells). Cells of the same configuration pair by seed and get a "
        "<b>paired t test of the log ratios</b> this run / baseline, with the 95 % interval of "
        "the ratio (the same ratio on every seed is a consistent change, p = 0); values that do "
        "not pair get a two-sided <b>Mann\u2013Whitney U test</b>. When the seeds of each side are "
        "copies of one run (<i>1 distinct seed</i>) no test runs: equal values are identical, a "
        "change is judged by the minimum effect alone. A change of at least " +
        Num(100.0 * kBaselineMinEffect, "%.0f") + " % with p &lt; " + Num(kAlpha) +
        " is a <b>regression</b> (red) when it is for the worse, an <b>improvement</b> (green) "
        "for the better; lower is better except for accuracies. Equal values on every seed are "
        "<i>identical</i>; a change of at least the minimum effect the test cannot confirm is "
        "<i>inconclusive</i> or <i>insufficient data</i>, with the reason. The verdict is the "
        "one of <code>adaptbench compare</code>: regression, improvement, mixed (both), "
        "unchanged, identical or not comparable. The values shown are means over the seeds.</p>";
    struct Row {
      int rank = 0;  // 0 regression, 1 improvement, 2 changed, 3 large but unconfirmed, 4 rest
      std::string html;
    };
    std::vector<Row> rows;
    std::map<std::string, int> counts, reasons;
    stats::Tally tally;  // the verdicts, for the one verdict of compare (stats::DecideSet)
    std::vector<std::string> only_ours, only_base;
    std::vector<std::pair<std::string, std::string>> different;  // group, differences
    std::set<GroupKey> keys;
    for (const auto& [k, g] : ours) keys.insert(k);
    for (const auto& [k, g] : theirs) keys.insert(k);
    std::vector<GroupKey> sorted(keys.begin(), keys.end());
    std::stable_sort(sorted.begin(), sorted.end(),
                     [&](const GroupKey& a, const GroupKey& b) { return axes.Less(a, b); });
    auto row_attrs = [&](const GroupKey& k, const std::string& metric, const std::string& cls,
                         const std::string& verdict, double p) {
      return "<tr" + (cls.empty() ? std::string() : " class=\"" + cls + "\"") + " data-robot=\"" +
             Esc(k.robot) + "\" data-method=\"" + Esc(k.method) + "\" data-load=\"" + Esc(k.load) +
             "\" data-noise=\"" + Esc(k.noise) + "\" data-metric=\"" + Esc(metric) +
             "\" data-verdict=\"" + Esc(verdict) + "\" data-p=\"" + Exact(p) + "\">" +
             TdL(Esc(k.robot)) +
             TdW("<a href=\"#" + Anchor("row", {k.robot, k.method, k.load, k.noise}) + "\">" +
                 Esc(k.method) + "</a>") +
             TdW(Esc(k.load)) + TdL(Esc(k.noise));
    };
    for (const GroupKey& k : sorted) {
      const std::string label = k.robot + " " + k.method + " " + k.load + " " + k.noise;
      const auto a = ours.find(k), b = theirs.find(k);
      if (a == ours.end()) {
        only_base.push_back(label);
        continue;
      }
      if (b == theirs.end()) {
        only_ours.push_back(label);
        continue;
      }
      const auto& na = a->second.by_seed;
      const auto& nb = b->second.by_seed;
      // the same configuration (the cells of the same seed, else the first cells)
      std::vector<std::string> diffs;
      bool common = false;
      for (const auto& [seed, bc] : nb) {
        const auto it = na.find(seed);
        if (it == na.end()) continue;
        common = true;
        for (const std::string& d :
             stats::ConfigDifferences(bc->at("config"), it->second->at("config")))
          if (std::find(diffs.begin(), diffs.end(), d) == diffs.end()) diffs.push_back(d);
      }
      if (!common)
        diffs = stats::ConfigDifferences(nb.begin()->second->at("config"),
                                         na.begin()->second->at("config"));
      if (!diffs.empty()) {
        std::string text;
        for (std::size_t i = 0; i < diffs.size() && i < 4; ++i) text += (i ? "; " : "") + diffs[i];
        if (diffs.size() > 4) text += "; and " + std::to_string(diffs.size() - 4) + " more";
        different.emplace_back(label, text);
        continue;
      }
      // status changes: a cell finished in the baseline and broken here is a regression
      for (const auto& [seed, bc] : nb) {
        const auto it = na.find(seed);
        if (it == na.end() || bc->at("status") == it->second->at("status")) continue;
        const std::string from = bc->at("status").get<std::string>();
        const std::string to = it->second->at("status").get<std::string>();
        auto rank = [](const std::string& st) { return st == "ok" ? 2 : st == "diverged" ? 1 : 0; };
        const bool worse = rank(to) < rank(from);
        const std::string verdict = worse ? "regressed" : "improved";
        ++counts[verdict];
        tally.Add(worse ? stats::Verdict::kRegressed : stats::Verdict::kImproved);
        rows.push_back({worse ? 0 : 1,
                        row_attrs(k, "status", worse ? "regression" : "improvement", verdict, 1.0) +
                            TdL("status of seed " + std::to_string(seed)) + "<td>" + Esc(to) +
                            "</td><td>" + Esc(from) +
                            "</td><td>\u2013</td><td>\u2013</td><td>"
                            "\u2013</td>" +
                            TdL(Tag(worse ? "worse" : "better") + " " + Esc(verdict)) + "</tr>\n"});
      }
      // the metrics, by seed
      std::map<std::string, std::map<std::uint64_t, double>> va, vb;
      for (const auto& [seed, c] : na)
        for (const auto& [m, v] : BaselineScalars(*c)) va[m][seed] = v;
      for (const auto& [seed, c] : nb)
        for (const auto& [m, v] : BaselineScalars(*c)) vb[m][seed] = v;
      std::set<std::string> names;
      for (const auto& [m, v] : va) names.insert(m);
      for (const auto& [m, v] : vb) names.insert(m);
      std::vector<std::string> metrics(names.begin(), names.end());
      SortMetrics(&metrics);
      for (const std::string& m : metrics) {
        if (!va.count(m) || !vb.count(m)) continue;
        const stats::SeedDecision sd =
            stats::DecideBySeed(vb[m], va[m], true, GateDirection(m), gate);
        const stats::Decision& d = sd.decision;
        const std::string verdict = stats::VerdictName(d.verdict);
        ++counts[verdict];
        tally.Add(d.verdict);
        int rank = 4;
        std::string cls, tag = Esc(verdict);
        if (d.verdict == stats::Verdict::kRegressed) {
          rank = 0;
          cls = "regression";
          tag = "<span class=\"tag worse\">regression</span>";
        } else if (d.verdict == stats::Verdict::kImproved) {
          rank = 1;
          cls = "improvement";
          tag = "<span class=\"tag better\">improvement</span>";
        } else if (d.verdict == stats::Verdict::kChanged) {
          rank = 2;
          cls = "changed";
        } else if (d.beyond_min_effect) {
          rank = 3;
          cls = "unconfirmed";
          ++reasons[verdict + ": " + d.note];
        }
        if (!d.note.empty() && rank >= 2) tag += " <span class=\"note\">" + Esc(d.note) + "</span>";
        const std::string rel =
            std::isfinite(d.rel_change) ? Num(100.0 * d.rel_change, "%+.1f") + " %" : "\u2013";
        const std::string ratio =
            std::isfinite(d.ratio_lo)
                ? Num(d.ratio) + " [" + Num(d.ratio_lo) + ", " + Num(d.ratio_hi) + "]"
                : "\u2013";
        std::string n =
            d.one_distinct ? "1 distinct seed"
            : d.paired     ? std::to_string(sd.seeds.size()) + " paired"
                       : std::to_string(sd.next.size()) + " / " + std::to_string(sd.base.size());
        if (!d.one_distinct && sd.base.size() >= 2 && d.base_distinct == 1)
          n += ", baseline: 1 distinct seed";
        if (!d.one_distinct && sd.next.size() >= 2 && d.new_distinct == 1)
          n += ", this run: 1 distinct seed";
        const std::string p_text = std::isnan(d.p_value) ? "no test" : Num(d.p_value, "%.3g");
        rows.push_back({rank, row_attrs(k, m, cls, verdict, d.p_value) + TdL(Esc(MetricTitle(m))) +
                                  "<td>" + Num(stats::ComputeStats(sd.next).mean) + "</td><td>" +
                                  Num(stats::ComputeStats(sd.base).mean) + "</td><td>" + rel +
                                  "</td><td>" + ratio + "</td><td>" + p_text +
                                  " <span "
                                  "class=\"n\">" +
                                  Esc(d.test) + ", " + n + "</span></td>" + TdL(tag) + "</tr>\n"});
      }
    }
    std::stable_sort(rows.begin(), rows.end(),
                     [](const Row& x, const Row& y) { return x.rank < y.rank; });
    // the counts, and why comparisons were not conclusive
    int total = 0, listed = 0;
    for (const auto& [v, n] : counts) total += n;
    for (const Row& row : rows) listed += row.rank <= 3;
    const stats::SetVerdict set_verdict = stats::DecideSet(tally);
    std::string verdict_note;
    if (set_verdict == stats::SetVerdict::kNotComparable) {
      verdict_note = !different.empty() ? "every group in common ran a different configuration"
                     : total == 0       ? "no group in common"
                                        : "";
    } else if (!different.empty()) {
      verdict_note =
          std::to_string(different.size()) + " groups of different configurations not compared";
    }
    h += "<p class=\"baseline-verdict\" data-verdict=\"" +
         std::string(stats::SetVerdictName(set_verdict)) +
         "\"><b>Verdict: " + stats::SetVerdictName(set_verdict) + "</b>" +
         (verdict_note.empty() ? std::string() : " (" + Esc(verdict_note) + ")") + ".</p>";
    h += "<p><b>" + std::to_string(counts["regressed"]) + " regressions</b>, " +
         std::to_string(counts["improved"]) + " improvements";
    for (const char* v :
         {"changed", "inconclusive", "insufficient data", "unchanged", "identical"}) {
      if (counts[v] > 0) h += ", " + std::to_string(counts[v]) + " " + v;
    }
    h += " in " + std::to_string(total) + " comparisons.</p>";
    if (!reasons.empty()) {
      h += "<ul class=\"baseline-reasons\">";
      for (const auto& [reason, n] : reasons) {
        h += "<li>" + std::to_string(n) + " \u00d7 " + Esc(reason) + "</li>";
      }
      h += "</ul>";
    }
    const std::vector<std::string> heads = {
        Th("robot", true),     Th("method", true),    Th("load", true),      Th("noise", true),
        Th("metric", true),    Th("this run (mean)"), Th("baseline (mean)"), Th("\u0394 %"),
        Th("ratio [95 % CI]"), Th("p (test, seeds)"), Th("verdict", true)};
    // the changed rows first; every row behind a toggle
    if (listed > 0) {
      std::string changed;
      for (const Row& row : rows)
        if (row.rank <= 3) changed += row.html;
      h += "<h3>Changes of at least " + Num(100.0 * kBaselineMinEffect, "%.0f") + " %</h3>" +
           TableOpen(heads, "sortable baseline-changes") + changed + kTableClose;
    } else {
      h += "<p>No change of at least " + Num(100.0 * kBaselineMinEffect, "%.0f") + " %.</p>";
    }
    std::string all;
    for (const Row& row : rows) all += row.html;
    h += "<details class=\"baseline-all\"><summary>All " + std::to_string(rows.size()) +
         " comparisons</summary>" + TableOpen(heads, "sortable baseline") + all + kTableClose +
         "</details>";
    if (!different.empty()) {
      h += "<p class=\"note warn\">" + std::to_string(different.size()) +
           " groups ran different configurations under the same labels and are not compared:";
      for (std::size_t i = 0; i < different.size(); ++i) {
        h += (i ? "; " : " ") + Esc(different[i].first) + " (" + Esc(different[i].second) + ")";
      }
      h += ".</p>";
    }
    auto list = [&](const std::vector<std::string>& v, const std::string& what) {
      if (v.empty()) return;
      h += "<p class=\"note warn\">" + std::to_string(v.size()) + " groups " + what + ": ";
      for (std::size_t i = 0; i < v.size(); ++i) h += (i ? ", " : "") + Esc(v[i]);
      h += ".</p>";
    };
    list(only_ours, "only in this run");
    list(only_base, "only in the baseline");
    regressions = counts["regressed"];
    improvements = counts["improved"];
    baseline_html = std::move(h);
  }

  // ----- the papers' headline figures beside ours (paper_figures.cc)
  void PaperFigures() {
    const json figures = ReadJsonFile(reports_dir / "paper_figures.json");
    page.AddSection("papers", "Paper figures", PaperFiguresHtml(data, figures, &paper_markdown));
  }

  // ----- the headline (headline.cc)
  void Headline() {
    page.AddSection("headline", "Headline", HeadlineHtml(data, regressions, improvements));
  }
};

// the link from a page in `out` to the cells of `results`; the report in DIR/report when
// `out` is empty
std::string CellsHref(const Results& results, const fs::path& out) {
  if (out.empty()) return "../cells/";
  const fs::path from = fs::weakly_canonical(fs::absolute(out));
  const fs::path to = fs::weakly_canonical(fs::absolute(results.dir / "cells"));
  fs::path rel = to.lexically_relative(from);
  if (rel.empty()) rel = to;
  std::string href = rel.generic_string();
  return href.empty() || href.back() == '/' ? href : href + "/";
}

struct Built {
  Page page;
  std::string paper_markdown, compared_markdown;
};

Built Build(const Results& results, const Results* baseline, const fs::path& reports_dir,
            const fs::path& out) {
  Builder b(results, baseline, reports_dir, CellsHref(results, out));
  b.FindSwitchCharts();
  if (baseline != nullptr) b.Baseline();
  b.Intro();
  b.Headline();
  b.SummaryTables();
  if (baseline != nullptr)
    b.page.AddSection("baseline", "Comparison with the baseline", b.baseline_html);
  b.PaperFigures();
  if (HasMethodCosts(results)) {
    b.page.AddSection("compared", "Methods compared",
                      MethodsComparedHtml(b.data, &b.page, &b.compared_markdown));
  }
  b.LearningCurves();
  b.Switches();
  b.NoiseCurves();
  b.Heatmaps();
  b.Estimates();
  std::vector<std::string> snapshot_problems;
  b.Snapshots(&snapshot_problems);
  b.Failures(snapshot_problems);
  b.Metadata();
  return {std::move(b.page), std::move(b.paper_markdown), std::move(b.compared_markdown)};
}

}  // namespace

Page BuildReport(const Results& results, const Results* baseline, const fs::path& reports_dir) {
  return Build(results, baseline, reports_dir, {}).page;
}

namespace {

// the report's own temporary siblings: ".<name>.tmp.<pid>" (one being written, or left by a
// killed report)
std::string TempPrefix(const fs::path& out) { return "." + out.filename().string() + ".tmp."; }

// An existing `out` must be a report: a directory with index.html (or empty); never a result
// directory or one of its files
void CheckReportOut(const fs::path& out) {
  results::CheckNotResultFile(out, "--out");
  std::error_code ec;
  if (!fs::exists(out, ec)) return;
  if (!fs::is_directory(out, ec)) {
    throw ConfigError("", "--out", out.string() + " exists and is not a directory");
  }
  if (!fs::is_regular_file(out / "index.html", ec) && !fs::is_empty(out, ec)) {
    throw ConfigError("", "--out",
                      out.string() +
                          " holds files but no report (index.html): write the report "
                          "elsewhere, as it replaces the directory whole");
  }
}

// `tmp` (the new report) takes the place of `out` in one step where the system allows it
// (renameat2 RENAME_EXCHANGE), else by two renames; the old report is removed after
void SwapIn(const fs::path& tmp, const fs::path& out) {
  std::error_code ec;
  if (!fs::exists(out, ec)) {
    fs::rename(tmp, out);
    return;
  }
  if (::renameat2(AT_FDCWD, tmp.c_str(), AT_FDCWD, out.c_str(), RENAME_EXCHANGE) == 0) {
    fs::remove_all(tmp);  // now the old report
    return;
  }
  const fs::path old = tmp.string() + ".old";
  fs::rename(out, old);
  fs::rename(tmp, out);
  fs::remove_all(old);
}

}  // namespace

ReportSummary WriteReport(const Results& results, const Results* baseline, const fs::path& out,
                          const fs::path& reports_dir) {
  // everything that can fail on input first, then the files
  CheckReportOut(out);
  const PageAssets assets = LoadPageAssets(reports_dir);
  const Built built = Build(results, baseline, reports_dir, out);
  const Page& page = built.page;
  const std::string html = page.Render(assets);
  ReportSummary s;
  // the whole report is written into a sibling directory and swapped in, so that a report
  // directory is always one report, even when the writing is killed
  fs::path final_out = out.lexically_normal();
  if (final_out.filename().empty()) final_out = final_out.parent_path();
  const fs::path parent = fs::absolute(final_out).parent_path();
  fs::create_directories(parent);
  const std::string prefix = TempPrefix(final_out);
  for (const fs::directory_entry& e : fs::directory_iterator(parent)) {
    if (e.path().filename().string().rfind(prefix, 0) == 0) fs::remove_all(e.path());
  }
  const fs::path tmp = parent / (prefix + std::to_string(::getpid()));
  fs::create_directories(tmp);
  for (const json& c : results.cells) {
    std::vector<std::string> files;
    if (c.contains("snapshots")) {
      for (const json& x : c.at("snapshots")) files.push_back(x.at("file").get<std::string>());
    }
    if (c.contains("filmstrip") && c.at("filmstrip").is_string())
      files.push_back(c.at("filmstrip").get<std::string>());
    for (const std::string& f : files) {
      const fs::path rel(f);
      bool inside = rel.is_relative() && !f.empty();
      for (const fs::path& part : rel) {
        if (part == "..") inside = false;
      }
      if (!inside || !fs::is_regular_file(results.dir / rel)) continue;  // listed in the page
      fs::create_directories((tmp / rel).parent_path());
      if (fs::exists(tmp / rel) && fs::equivalent(results.dir / rel, tmp / rel)) continue;
      fs::copy_file(results.dir / rel, tmp / rel, fs::copy_options::overwrite_existing);
      ++s.snapshots;
    }
  }
  WriteFileAtomic(tmp / "summary.csv", SummaryCsv(results));
  WriteFileAtomic(tmp / "cells.csv", CellsCsv(results));
  if (!built.paper_markdown.empty()) {
    WriteFileAtomic(tmp / "paper_figures.md",
                    "# Paper figures: " + EscapeMarkdown(results.sweep_name) + "\n\nWritten by " +
                        MarkdownCode("adaptbench report " + results.dir.string()) + ".\n\n" +
                        TerminalSafeLines(built.paper_markdown));
  }
  if (!built.compared_markdown.empty()) {
    WriteFileAtomic(tmp / "methods_compared.md",
                    "# Methods compared: " + EscapeMarkdown(results.sweep_name) +
                        "\n\nWritten by " +
                        MarkdownCode("adaptbench report " + results.dir.string()) + ".\n\n" +
                        TerminalSafeLines(built.compared_markdown));
  }
  WriteFileAtomic(tmp / "index.html", html);
  SwapIn(tmp, final_out);
  s.index = final_out / "index.html";
  s.charts = page.chart_count();
  s.bytes = html.size();
  return s;
}

}  // namespace adb::report
