// The papers' headline figures beside ours (reports/paper_figures.json): one row per figure —
// the paper's value, ours (summary.json's mean ± half its 95 % interval for the matching
// group), their ratio, and whether the paper's ordering of figures holds among ours. The HTML
// table and the Markdown of paper_figures.md (the README's tables) come from the same rows.

#include <optional>
#include <set>
#include <string>
#include <vector>

#include "common/terminal.h"
#include "report/report_data.h"

namespace adb::report::internal {
namespace {

struct PaperRow {
  std::string quantity, source, metric, method_wanted;
  std::optional<double> paper;  // null: the paper shows it in a figure only
  std::string note;             // the figure's own note
  // the matching group (the first in sweep order) and the others that match too
  std::optional<GroupKey> group;
  std::vector<GroupKey> also;
  std::optional<Stat> ours;
  // the paper's ordering against the other rows of the same metric and load
  int pairs = 0, holds = 0;
  std::vector<std::string> broken;  // the quantities it does not hold against
};

struct PaperTable {
  std::string sweep, title, note;
  std::vector<PaperRow> rows;
};

// the method labels of the cells whose method has `want`'s name and parameters (and label)
std::set<std::string> MatchMethods(const Results& r, const json& want) {
  std::set<std::string> labels;
  for (const json& c : r.cells) {
    const json& m = c.at("config").at("method");
    if (!m.contains("name") || m.at("name") != want.at("name")) continue;
    if (want.contains("label") && c.at("labels").at("method") != want.at("label")) continue;
    bool match = true;
    if (want.contains("params")) {
      for (const auto& [key, value] : want.at("params").items()) {
        if (!m.contains("params") || !m.at("params").contains(key) ||
            m.at("params").at(key) != value)
          match = false;
      }
    }
    if (match) labels.insert(c.at("labels").at("method").get<std::string>());
  }
  return labels;
}

std::string Wanted(const json& method) {
  if (method.contains("label")) return method.at("label").get<std::string>();
  return method.at("name").get<std::string>() +
         (method.contains("params") && !method.at("params").empty()
              ? " " + method.at("params").dump()
              : std::string());
}

PaperRow RowOf(const ReportData& d, const json& e) {
  PaperRow row;
  row.quantity = e.at("quantity").get<std::string>();
  row.source = e.at("source").get<std::string>();
  row.metric = e.at("metric").get<std::string>();
  row.method_wanted = Wanted(e.at("method"));
  if (e.at("value").is_number()) row.paper = e.at("value").get<double>();
  if (e.contains("note")) row.note = e.at("note").get<std::string>();
  const std::set<std::string> labels = MatchMethods(d.r, e.at("method"));
  std::set<std::string> loads;
  if (e.contains("loads")) {
    for (const json& l : e.at("loads")) loads.insert(l.get<std::string>());
  }
  std::vector<GroupKey> matched;
  for (const auto& [k, g] : d.groups) {
    if (labels.count(k.method) == 0) continue;
    if (!loads.empty() && loads.count(k.load) == 0) continue;
    matched.push_back(k);
  }
  std::sort(matched.begin(), matched.end(),
            [&](const GroupKey& a, const GroupKey& b) { return d.axes.Less(a, b); });
  if (!matched.empty()) {
    row.group = matched.front();
    row.also.assign(matched.begin() + 1, matched.end());
    row.ours = StatOf(d.groups.at(matched.front()), row.metric);
  }
  return row;
}

// the paper's order of two figures holds among ours when the larger paper value has the larger
// mean; compared within a metric and a load, where the paper's values differ
void Orderings(PaperTable* t) {
  for (std::size_t i = 0; i < t->rows.size(); ++i) {
    for (std::size_t j = 0; j < t->rows.size(); ++j) {
      if (i == j) continue;
      PaperRow& a = t->rows[i];
      const PaperRow& b = t->rows[j];
      if (a.metric != b.metric || !a.paper || !b.paper || *a.paper == *b.paper) continue;
      if (!a.ours || !b.ours || !a.group || !b.group || a.group->load != b.group->load) continue;
      ++a.pairs;
      if ((*a.paper < *b.paper) == (a.ours->mean < b.ours->mean)) {
        ++a.holds;
      } else {
        a.broken.push_back(b.quantity);
      }
    }
  }
}

std::vector<PaperTable> Tables(const ReportData& d, const json& figures) {
  std::vector<std::string> names;
  std::string rest = d.r.sweep_name;
  while (!rest.empty()) {
    const std::size_t plus = rest.find('+');
    names.push_back(rest.substr(0, plus));
    rest = plus == std::string::npos ? "" : rest.substr(plus + 1);
  }
  std::vector<PaperTable> tables;
  for (const std::string& sweep : names) {
    if (!figures.contains("sweeps") || !figures.at("sweeps").contains(sweep)) continue;
    const json& f = figures.at("sweeps").at(sweep);
    PaperTable t{sweep, f.value("title", std::string()), f.value("note", std::string()), {}};
    for (const json& e : f.at("figures")) t.rows.push_back(RowOf(d, e));
    Orderings(&t);
    tables.push_back(std::move(t));
  }
  return tables;
}

std::string OursText(const PaperRow& row) {
  if (!row.ours) return "";
  const Stat& s = *row.ours;
  return Num(s.mean, "%.3g") + (CiText(s).empty() ? std::string() : " " + CiText(s)) +
         " (n=" + std::to_string(s.n) + ")";
}

std::string RatioText(const PaperRow& row) {
  if (!row.ours || !row.paper || *row.paper == 0.0) return "";
  return Num(row.ours->mean / *row.paper, "%.2g");
}

std::string OrderText(const PaperRow& row) {
  if (row.pairs == 0) return "";
  return std::string(row.holds == row.pairs ? "holds" : "broken") + " (" +
         std::to_string(row.holds) + " of " + std::to_string(row.pairs) + ")";
}

std::string Where(const GroupKey& k) { return k.robot + ", " + k.load + ", noise " + k.noise; }

std::string HtmlTable(const ReportData& d, const PaperTable& t) {
  std::string h = "<h3>" + Esc(t.sweep) + ": " + Esc(t.title) + "</h3>";
  if (!t.note.empty()) h += "<p>" + Esc(t.note) + "</p>";
  h +=
      TableOpen({Th("quantity", true), Th("paper"), Th("ours (mean \u00b1 CI)"), Th("ours / paper"),
                 Th("paper's ordering", true), Th("our method and group", true)},
                "paper");
  for (const PaperRow& row : t.rows) {
    std::string where = "<code>" + Esc(row.method_wanted) + "</code>";
    if (row.group) {
      where =
          "<a href=\"#" +
          Anchor("row", {row.group->robot, row.group->method, row.group->load, row.group->noise}) +
          "\"><code>" + Esc(row.group->method) + "</code></a><br><span class=\"n\">" +
          Esc(Where(*row.group)) + "</span>";
      if (!row.also.empty()) {
        where += "<br><span class=\"n\">also matches " + std::to_string(row.also.size()) +
                 " other groups (the first in sweep order is shown)</span>";
      }
    }
    std::string order = "<td class=\"na l\">\u2013</td>";
    if (row.pairs > 0) {
      std::string title = row.broken.empty() ? "" : "not against: ";
      for (std::size_t i = 0; i < row.broken.size(); ++i) title += (i ? "; " : "") + row.broken[i];
      order = "<td class=\"l " + std::string(row.holds == row.pairs ? "holds" : "broken") + "\"" +
              (title.empty() ? std::string() : " title=\"" + Esc(title) + "\"") + ">" +
              Esc(OrderText(row)) + "</td>";
    }
    h += "<tr data-metric=\"" + Esc(row.metric) + "\" data-method=\"" + Esc(row.method_wanted) +
         "\">" +
         TdW(Esc(row.quantity) + "<br><span class=\"n\">" + Esc(row.source) +
             (row.note.empty() ? std::string() : "; " + Esc(row.note)) + "</span>") +
         (row.paper ? "<td>" + Num(*row.paper, "%.4g") + "</td>"
                    : std::string("<td class=\"na\">in a figure only</td>")) +
         (row.ours
              ? "<td data-mean=\"" + Exact(row.ours->mean) + "\">" + StatHtml(*row.ours) + "</td>"
              : std::string("<td class=\"na\">") +
                    (row.group ? "not measured" : "not in these results") + "</td>") +
         (RatioText(row).empty() ? std::string("<td class=\"na\">\u2013</td>")
                                 : "<td>" + RatioText(row) + "</td>") +
         order + TdW(where) + "</tr>\n";
  }
  (void)d;
  return h + kTableClose;
}

std::string MarkdownTable(const PaperTable& t) {
  std::string m = "### " + EscapeMarkdown(t.sweep) + ": " + EscapeMarkdown(t.title) + "\n\n";
  m += "| quantity | paper | ours (mean ± CI) | ours / paper | paper's ordering | our method, "
       "group |\n";
  m += "|---|---:|---:|---:|---|---|\n";
  for (const PaperRow& row : t.rows) {
    m += "| " + EscapeMarkdown(row.quantity) + " | " +
         (row.paper ? Num(*row.paper, "%.4g") : std::string("figure only")) + " | " +
         (row.ours ? OursText(row) : std::string(row.group ? "not measured" : "not run")) + " | " +
         RatioText(row) + " | " + OrderText(row) + " | " +
         (row.group
              ? "`" + EscapeMarkdown(row.group->method) + "`, " + EscapeMarkdown(Where(*row.group))
              : "`" + EscapeMarkdown(row.method_wanted) + "`") +
         " |\n";
  }
  return m + "\n";
}

}  // namespace

std::string PaperFiguresHtml(const ReportData& d, const json& figures, std::string* markdown) {
  std::string h =
      "<p>For each replication sweep in these results, the headline numbers the papers report "
      "beside ours: the matching method's mean over seeds with its 95 % confidence "
      "interval (the summary's value for that group), their ratio, and whether the paper's "
      "ordering holds: among the figures of the same metric and load whose paper values differ, "
      "does ours order them the same way? The simulators differ, so a replication reproduces "
      "orderings and rough magnitudes, not the digits. <code>paper_figures.md</code> beside "
      "this page holds the same tables in Markdown.</p>";
  const std::vector<PaperTable> tables = Tables(d, figures);
  for (const PaperTable& t : tables) {
    h += HtmlTable(d, t);
    if (markdown != nullptr) *markdown += MarkdownTable(t);
  }
  if (tables.empty()) {
    h += "<p>No replication sweep in these results (sweep <b>" +
         Esc(d.r.sweep_name.empty() ? "unknown" : d.r.sweep_name) +
         "</b>; the replication sweeps are ";
    bool first = true;
    if (figures.contains("sweeps")) {
      for (const auto& [name, f] : figures.at("sweeps").items()) {
        h += (first ? "" : ", ") + std::string("<code>") + Esc(name) + "</code>";
        first = false;
      }
    }
    h += ").</p>";
  }
  return h;
}

}  // namespace adb::report::internal
