#include "compare/history_page.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <tuple>

#include "common/json_io.h"
#include "compare/format.h"

namespace adb::compare {
namespace {

using nlohmann::json;
using report::EscapeHtml;

std::string Short(const std::string& commit) { return commit.substr(0, 12); }

std::string Title(const HistorySeries& s) {
  if (s.kind == "metric") return s.quantity;
  return s.source + ": " + s.quantity + (s.unit.empty() ? "" : " [" + s.unit + "]");
}

// the encoding shared by the layers
json Encoding(bool legend) {
  json color = {{"field", "series"}, {"type", "nominal"}, {"title", "group"}};
  if (!legend) color["legend"] = nullptr;
  return {{"x",
           {{"field", "nightly"},
            {"type", "ordinal"},
            {"title", "nightly (UTC date, commit)"},
            {"axis", {{"labelAngle", -40}}}}},
          {"y",
           {{"field", "ratio"},
            {"type", "quantitative"},
            {"title", "median / first nightly's"},
            {"scale", {{"zero", false}}}}},
          {"color", color},
          {"tooltip", json::array({{{"field", "series"}, {"title", "group"}},
                                   {{"field", "commit"}},
                                   {{"field", "date"}},
                                   {{"field", "subject"}},
                                   {{"field", "median"}, {"format", ".4g"}},
                                   {{"field", "n"}, {"title", "values"}},
                                   {{"field", "verdict"}, {"title", "vs previous"}},
                                   {{"field", "change"}},
                                   {{"field", "p"}, {"format", ".3g"}},
                                   {{"field", "change_point"}, {"title", "change point"}}})}};
}

json Marker(const std::string& filter, const std::string& shape, const std::string& color, int size,
            bool filled, bool legend) {
  json enc = Encoding(legend);
  enc.erase("color");
  return {{"transform", json::array({{{"filter", filter}}})},
          {"mark",
           {{"type", "point"},
            {"shape", shape},
            {"size", size},
            {"filled", filled},
            {"color", color},
            {"strokeWidth", 2}}},
          {"encoding", enc}};
}

}  // namespace

bool Charted(const HistorySeries& s) { return s.direction != Direction::kUnknown; }

std::vector<std::pair<std::string, json>> HistoryCharts(const HistoryModel& m) {
  using Key = std::tuple<std::string, std::string, std::string>;
  std::vector<Key> order;
  std::map<Key, std::vector<const HistorySeries*>> charts;
  for (const HistorySeries& s : m.series) {
    if (!Charted(s)) continue;
    const Key key{s.kind, s.source, s.quantity};
    if (charts.find(key) == charts.end()) order.push_back(key);
    charts[key].push_back(&s);
  }
  std::vector<std::pair<std::string, json>> out;
  for (const Key& key : order) {
    const std::vector<const HistorySeries*>& list = charts.at(key);
    json rows = json::array();
    for (const HistorySeries* s : list) {
      std::set<int> cps;
      for (const ChangePoint& c : s->change_points) cps.insert(c.index);
      const double first = s->points.empty() ? 0.0 : s->points.front().median;
      for (std::size_t i = 0; i < s->points.size(); ++i) {
        const HistoryPoint& p = s->points[i];
        const HistoryEntry& e = m.entries[p.entry];
        const double ratio = first != 0.0 ? p.median / first : 1.0;
        // "2026-12-13 20:10 124d1c5": sorts as the nightlies do
        std::string label = e.date.size() >= 16
                                ? std::string(e.date, 0, 10).append(" ").append(e.date, 11, 5)
                                : e.date;
        label.append(" ").append(e.commit, 0, std::min<std::size_t>(7, e.commit.size()));
        rows.push_back(
            {{"series", s->item},
             {"nightly", label},
             {"date", e.date},
             {"commit", Short(e.commit) + (e.dirty ? " (dirty)" : "")},
             {"subject", e.subject},
             {"median", std::isfinite(p.median) ? json(p.median) : json(nullptr)},
             {"ratio", std::isfinite(ratio) ? json(ratio) : json(nullptr)},
             {"n", p.values.size()},
             {"verdict", i == 0 ? std::string("first") : std::string(ToString(p.verdict))},
             {"change", i == 0 ? std::string("") : Percent(p.rel_change)},
             {"p", p.p_value},
             {"change_point", cps.count(static_cast<int>(i)) > 0}});
      }
    }
    const bool legend = list.size() <= 16;
    json line_enc = Encoding(legend);
    line_enc.erase("tooltip");
    json spec = {
        {"$schema", "https://vega.github.io/schema/vega-lite/v6.json"},
        {"width", 860},
        {"height", 280},
        // below the plot: long series labels would push a legend on the right off the page
        {"config", {{"legend", {{"orient", "bottom"}, {"columns", 2}, {"labelLimit", 560}}}}},
        {"data", {{"values", rows}}},
        {"layer",
         json::array(
             {{{"mark", {{"type", "line"}, {"opacity", 0.6}}}, {"encoding", line_enc}},
              {{"mark", {{"type", "point"}, {"filled", true}, {"size", 30}}},
               {"encoding", Encoding(legend)}},
              Marker("datum.verdict == 'regressed'", "triangle-up", "#d62728", 170, true, legend),
              Marker("datum.verdict == 'improved'", "triangle-down", "#2ca02c", 170, true, legend),
              Marker("datum.change_point", "diamond", "#000000", 320, false, legend)})}};
    out.emplace_back(Title(*list.front()), std::move(spec));
  }
  return out;
}

void WriteHistoryPage(const HistoryModel& m, const std::filesystem::path& out,
                      const report::PageAssets& assets) {
  report::Page page("adaptbench history");
  const std::size_t n = m.entries.size();
  std::string intro = "<p>" + std::to_string(n) + " nightlies";
  if (n > 0) {
    intro += ", " + EscapeHtml(m.entries.front().date) + " to " + EscapeHtml(m.entries.back().date);
  }
  intro +=
      ". Each step is tested against the previous nightly as <code>adaptbench compare</code> "
      "does: result metrics of the same configuration pair by seed and get a paired Student t "
      "test of the per-seed log ratios ln(new / previous) (n &minus; 1 degrees of freedom; the "
      "same ratio on every seed has p = 0), seeds that are copies of one run (1 distinct seed) "
      "no test but the minimum effect alone, and values that do not pair (benchmark "
      "repetitions, other seeds) a two-sided Mann–Whitney U test; alpha " +
      Fmt("%g", m.options.alpha) + ", minimum effect " + Percent(m.options.min_effect).substr(1) +
      " (a change of at least it counts): <span style=\"color:#d62728\">&#9650; regressed</span>, "
      "<span style=\"color:#2ca02c\">&#9660; improved</span>; &#9671; marks a change point "
      "(binary segmentation of the medians with a permutation test of the best split).</p>";
  if (!m.skipped.empty()) {
    intro += "<p>Skipped (incomplete): ";
    for (std::size_t i = 0; i < m.skipped.size(); ++i) {
      intro += (i ? ", " : "") + EscapeHtml(m.skipped[i]);
    }
    intro += "</p>";
  }
  page.SetIntro(intro);

  // the nightlies
  std::string table =
      "<div class=\"table-wrap\"><table "
      "class=\"sortable\"><thead><tr><th>nightly</th><th>date</th><th>commit</th>"
      "<th>subject</th><th>regressed</th><th>improved</th><th>unchanged</th>"
      "<th>insufficient data</th><th>identical</th><th>inconclusive</th>"
      "<th>different configuration</th></tr></thead><tbody>";
  for (std::size_t i = 0; i < n; ++i) {
    const HistoryEntry& e = m.entries[i];
    const json& c = m.step_counts[i];
    auto cell = [&](const char* k) {
      return c.is_object() && c.contains(k) ? std::to_string(c.at(k).get<int>())
                                            : std::string("&ndash;");
    };
    table += "<tr><td class=\"l wrap\">" + EscapeHtml(e.name) + "</td><td>" + EscapeHtml(e.date) +
             "</td><td><code>" + EscapeHtml(Short(e.commit)) + (e.dirty ? " (dirty)" : "") +
             "</code></td><td class=\"l wrap\">" + EscapeHtml(e.subject) + "</td><td>" +
             cell("regressed") + "</td><td>" + cell("improved") + "</td><td>" + cell("unchanged") +
             "</td><td>" + cell("insufficient_data") + "</td><td>" + cell("identical") +
             "</td><td>" + cell("inconclusive") + "</td><td>" + cell("different_config") +
             "</td></tr>";
  }
  table += "</tbody></table></div>";
  page.AddSection("nightlies", "Nightlies", table);

  // regressions and change points, as lists
  std::string regressions, changes;
  int n_reg = 0, n_cp = 0;
  for (const HistorySeries& s : m.series) {
    for (std::size_t i = 1; i < s.points.size(); ++i) {
      const HistoryPoint& p = s.points[i];
      if (p.verdict != Verdict::kRegressed) continue;
      ++n_reg;
      const HistoryEntry& e = m.entries[p.entry];
      regressions +=
          "<tr><td>" + EscapeHtml(e.name) + "</td><td>" + EscapeHtml(s.item) + "</td><td>" +
          EscapeHtml(Title(s)) + "</td><td>" + Percent(p.rel_change) + "</td><td>" +
          (std::isnan(p.p_value) ? std::string("no test") : Fmt("%.3g", p.p_value)) + "</td></tr>";
    }
    for (const ChangePoint& c : s.change_points) {
      ++n_cp;
      const HistoryEntry& e = m.entries[s.points[c.index].entry];
      changes += "<tr><td>" + EscapeHtml(e.name) + "</td><td>" + EscapeHtml(s.item) + "</td><td>" +
                 EscapeHtml(Title(s)) + "</td><td>" + Fmt("%.4g", c.before) + " &rarr; " +
                 Fmt("%.4g", c.after) + "</td><td>" + Fmt("%.3g", c.p_value) + "</td></tr>";
    }
  }
  const std::string head =
      "<div class=\"table-wrap\"><table "
      "class=\"sortable\"><thead><tr><th>nightly</th><th>item</th><th>quantity</th>";
  page.AddSection("regressions", "Regressions (" + std::to_string(n_reg) + ")",
                  n_reg ? head + "<th>change</th><th>p</th></tr></thead><tbody>" + regressions +
                              "</tbody></table></div>"
                        : "<p>None.</p>");
  page.AddSection("change-points", "Change points (" + std::to_string(n_cp) + ")",
                  n_cp
                      ? head + "<th>median before &rarr; after</th><th>p</th></tr></thead><tbody>" +
                            changes + "</tbody></table></div>"
                      : "<p>None.</p>");

  // one chart per tracked quantity
  std::string metric_html, bench_html;
  const auto charts = HistoryCharts(m);
  std::size_t k = 0;
  std::vector<std::string> kinds;
  {
    using Key = std::tuple<std::string, std::string, std::string>;
    std::vector<Key> seen;
    for (const HistorySeries& s : m.series) {
      if (!Charted(s)) continue;
      const Key key{s.kind, s.source, s.quantity};
      if (std::find(seen.begin(), seen.end(), key) == seen.end()) {
        seen.push_back(key);
        kinds.push_back(s.kind);
      }
    }
  }
  for (const auto& [title, spec] : charts) {
    const std::string html = "<h3>" + EscapeHtml(title) + "</h3>" +
                             page.Chart(spec, "median over the nightlies, relative to the first");
    (kinds[k++] == "metric" ? metric_html : bench_html) += html;
  }
  page.AddSection("metrics", "Result metrics", metric_html.empty() ? "<p>None.</p>" : metric_html);
  page.AddSection("benchmarks", "Benchmarks", bench_html.empty() ? "<p>None.</p>" : bench_html);
  page.Write(out, assets);
  WriteFileAtomic(out / "history.json", ToJson(m).dump(1) + "\n");
}

}  // namespace adb::compare
