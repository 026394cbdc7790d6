// The report's headline: per robot, load and noise level, the best learned method on the
// robot's headline metric beside the bounds (feedback only and privileged, results/bounds.h), and
// the counts a reader acts on (regressions against a baseline, failed, diverged and unfinished
// cells).

#include <string>
#include <vector>

#include "report/report_data.h"

namespace adb::report::internal {
namespace {

struct Ranked {
  std::string method;
  Stat stat;
};

// "3.2e-05 ± 1e-06" (or "[lo, hi]", CiText) in a table cell, with the exact mean for scripts and
// sorting
std::string StatTd(const Stat& s, const std::string& cls = "") {
  return "<td" + (cls.empty() ? std::string() : " class=\"" + cls + "\"") + " data-mean=\"" +
         Exact(s.mean) + "\">" + Num(s.mean) + CiSpan(s, "<br>") + "</td>";
}

std::string MethodCell(const std::string& robot, const std::string& method, const std::string& load,
                       const std::string& noise) {
  return "<a href=\"#" + Anchor("row", {robot, method, load, noise}) + "\">" + Esc(method) + "</a>";
}

// a bound's line in the privileged bounds' cell: its name (linked), its mean with the data for
// scripts, what it knows on hover
std::string BoundLine(const ReportData& d, const std::string& robot, const Ranked& b,
                      const std::string& load, const std::string& noise) {
  return "<div class=\"bound-line\" data-method=\"" + Esc(b.method) + "\" data-mean=\"" +
         Exact(b.stat.mean) + "\" title=\"" + Esc(d.Bound(b.method).Label()) + "\">" +
         MethodCell(robot, b.method, load, noise) + " " + Num(b.stat.mean) +
         (b.stat.has_ci && b.stat.n > 1
              ? " <span class=\"ci\">\u00b1 " + Num((b.stat.hi - b.stat.lo) / 2, "%.2g") + "</span>"
              : std::string()) +
         "</div>";
}

// the feedback-only bound's cell: its mean, and its name when it is not called pd
std::string BoundTd(const ReportData& d, const std::string& robot, const Ranked& b,
                    const std::string& load, const std::string& noise) {
  if (b.method == "pd") {
    std::string td = StatTd(b.stat, "bound");
    return td.insert(3, " data-method=\"pd\"");
  }
  return "<td class=\"bound l\">" + BoundLine(d, robot, b, load, noise) + "</td>";
}

// do the 95 % intervals of two means overlap?
bool Overlap(const Stat& a, const Stat& b) {
  return a.has_ci && b.has_ci && a.lo <= b.hi && b.lo <= a.hi;
}

std::string RobotTable(const ReportData& d, const std::string& robot) {
  const std::string metric = HeadlineMetric(d, robot);
  if (metric.empty()) return "";
  const bool lower = LowerIsBetter(metric);
  std::string rows;
  for (const std::string& load : d.axes.loads) {
    for (const std::string& noise : d.axes.noises) {
      // the learned methods ranked; the bounds apart: the feedback-only one (pd) and every
      // privileged one, by the cells' costs (results/bounds.h)
      std::vector<Ranked> learned, privileged;
      std::optional<Ranked> feedback;
      for (const std::string& method : d.axes.methods) {
        const auto g = d.groups.find({robot, method, load, noise});
        if (g == d.groups.end()) continue;
        const auto s = StatOf(g->second, metric);
        if (!s) continue;
        switch (d.Bound(method).kind) {
          case results::BoundKind::kFeedbackOnly:
            if (!feedback) feedback = Ranked{method, *s};
            break;
          case results::BoundKind::kPrivileged:
            privileged.push_back({method, *s});
            break;
          case results::BoundKind::kNone:
            learned.push_back({method, *s});
            break;
        }
      }
      if (learned.empty() && !feedback && privileged.empty()) continue;
      std::stable_sort(learned.begin(), learned.end(), [&](const Ranked& a, const Ranked& b) {
        return lower ? a.stat.mean < b.stat.mean : a.stat.mean > b.stat.mean;
      });
      std::string r =
          "<tr data-robot=\"" + Esc(robot) + "\" data-load=\"" + Esc(load) + "\" data-noise=\"" +
          Esc(noise) + "\"" +
          (learned.empty() ? std::string() : " data-best=\"" + Esc(learned[0].method) + "\"") +
          ">" + TdW(Esc(load)) + TdL(Esc(noise));
      if (learned.empty()) {
        r += "<td class=\"na l\" colspan=\"4\">no learned method</td>";
      } else {
        const Ranked& best = learned[0];
        std::string note;
        if (learned.size() > 1 && Overlap(best.stat, learned[1].stat))
          note = " <span class=\"n\">(interval overlaps the next)</span>";
        r += TdW(MethodCell(robot, best.method, load, noise) + note) + StatTd(best.stat);
        if (learned.size() > 1) {
          r += TdW(MethodCell(robot, learned[1].method, load, noise)) + StatTd(learned[1].stat);
        } else {
          r += "<td class=\"na l\">\u2013</td><td class=\"na\">\u2013</td>";
        }
      }
      r += feedback ? BoundTd(d, robot, *feedback, load, noise)
                    : std::string("<td class=\"na\">\u2013</td>");
      if (privileged.empty()) {
        r += "<td class=\"na\">\u2013</td>";
      } else {
        std::string cell;
        for (const Ranked& p : privileged) cell += BoundLine(d, robot, p, load, noise);
        r += "<td class=\"bound l\" data-bounds=\"" + std::to_string(privileged.size()) + "\">" +
             cell + "</td>";
      }
      rows += r + "</tr>\n";
    }
  }
  if (rows.empty()) return "";
  return "<h3>" + Esc(robot) + ": " + Esc(MetricAxis(metric)) +
         (lower ? " (lower is better)" : " (higher is better)") + "</h3>\n" +
         TableOpen({Th("load", true), Th("noise", true), Th("best learned method", true),
                    Th("mean \u00b1 CI"), Th("next best", true), Th("mean \u00b1 CI"),
                    Th("bound: feedback only"), Th("bounds: privileged", true)},
                   "headline") +
         rows + kTableClose;
}

}  // namespace

std::string HeadlineHtml(const ReportData& d, int regressions, int improvements) {
  int ok = 0, diverged = 0, failed = 0;
  for (const json& c : d.r.cells) {
    const std::string s = c.at("status").get<std::string>();
    (s == "ok" ? ok : s == "diverged" ? diverged : failed) += 1;
  }
  auto count = [](int n, const std::string& what, const std::string& href, const char* cls) {
    std::string t = std::to_string(n) + " " + what;
    if (n > 0 && !href.empty()) t = "<a href=\"" + href + "\">" + t + "</a>";
    return "<li class=\"" + std::string(n > 0 ? cls : "zero") + "\">" + t + "</li>";
  };
  std::string h = "<ul class=\"counts\">";
  if (d.base != nullptr) {
    h += count(regressions, regressions == 1 ? "regression" : "regressions", "#baseline", "bad") +
         count(improvements, improvements == 1 ? "improvement" : "improvements", "#baseline",
               "good");
  } else {
    h += "<li class=\"zero\">no baseline (<code>adaptbench report DIR --baseline OTHER</code> "
         "compares)</li>";
  }
  h += count(failed, "failed", "#failures", "bad") +
       count(diverged, "diverged", "#failures", "warn") +
       count(static_cast<int>(d.r.unreadable.size()), "unreadable", "#failures", "bad") +
       count(static_cast<int>(d.r.not_run.size()), "not run", "#failures", "warn") +
       count(ok, "ok", "", "zero") + "</ul>";
  h += "<p>Per robot, load and noise level: the best learned method on the robot's headline "
       "metric and the next best, mean over seeds with its 95 % confidence interval, beside "
       "the bounds \u2014 the feedback-only one (<code>pd</code>: what no model gives) and every "
       "privileged method (its cells' <code>costs.privileged</code>: the true dynamics, the true "
       "regressor or context, or data of the test condition, whatever the method's name; hover "
       "one for what it knows). Bounds are never ranked or called the best learned method. A "
       "method links to its row in the summary; the data download as "
       "<a href=\"summary.csv\" download>summary.csv</a> (per group and metric) and "
       "<a href=\"cells.csv\" download>cells.csv</a> (per cell).</p>";
  std::string tables;
  for (const std::string& robot : d.axes.robots) tables += RobotTable(d, robot);
  if (tables.empty()) tables = "<p>No headline metric in these results.</p>";
  return h + tables;
}

}  // namespace adb::report::internal
