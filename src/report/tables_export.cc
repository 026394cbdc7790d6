// The report's downloads: summary.csv (one row per group and metric, from summary.json, with
// whether the group's method is a bound) and cells.csv (one row per cell with its summary
// scalars), RFC 4180 quoting, spreadsheet-safe (no formulas, no control characters).

#include <cstdlib>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "common/terminal.h"
#include "report/report_data.h"

namespace adb::report::internal {
namespace {

// whether `s` is a decimal number as CsvNumber writes it ("-0.5", "1e-07")
bool IsNumber(const std::string& s) {
  if (s.empty() || s.find_first_of("xXpPiInN") != std::string::npos) return false;
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size();
}

// A field safe for a spreadsheet: control characters escaped as on a terminal (a label may
// hold an escape sequence); text that a spreadsheet would read as a formula (a leading `=`,
// `+`, `-`, `@`, tab or carriage return) prefixed with `'`, numbers kept as they are; then
// quoted when it holds a comma, a quote, a line break or leading/trailing space.
std::string Csv(const std::string& field) {
  std::string s = field;
  if (!s.empty() && std::string_view("=+-@\t\r").find(s.front()) != std::string_view::npos &&
      !IsNumber(s)) {
    s.insert(s.begin(), '\'');
  }
  s = TerminalSafe(s);
  const bool quote = s.find_first_of(",\"\r\n") != std::string::npos ||
                     (!s.empty() && (s.front() == ' ' || s.back() == ' '));
  if (!quote) return s;
  std::string q = "\"";
  for (const char c : s) {
    q += c;
    if (c == '"') q += c;
  }
  return q + "\"";
}

std::string CsvNumber(const json& v) {
  if (!v.is_number()) return "";
  return Exact(v.get<double>());
}

std::string Line(const std::vector<std::string>& fields) {
  std::string l;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (i > 0) l += ',';
    l += Csv(fields[i]);
  }
  return l + "\r\n";
}

}  // namespace

std::string SummaryCsv(const Results& r) {
  std::string out =
      Line({"robot", "method", "load", "noise", "metric", "mean", "std", "ci95_low", "ci95_high",
            "n", "ci_method", "ci_of", "n_seeds", "n_distinct", "bound"});
  const auto bounds = results::MethodBounds(r.cells);
  for (const json& g : r.summary.at("groups")) {
    const std::string method = g.at("method").get<std::string>();
    const auto b = bounds.find(method);
    const std::string bound = (b != bounds.end() ? b->second : results::BoundByName(method)).Id();
    std::vector<std::string> names;
    for (const auto& [name, m] : g.at("metrics").items()) names.push_back(name);
    SortMetrics(&names);
    for (const std::string& name : names) {
      const json& m = g.at("metrics").at(name);
      if (!m.is_object()) continue;
      const json ci = m.value("ci95", json());
      const auto text = [&](const char* k) {
        return m.contains(k) && m.at(k).is_string() ? m.at(k).get<std::string>() : std::string();
      };
      const auto count = [&](const char* k) {
        return m.contains(k) && m.at(k).is_number() ? m.at(k).dump() : std::string();
      };
      out += Line({g.at("robot").get<std::string>(), g.at("method").get<std::string>(),
                   g.at("load").get<std::string>(), g.at("noise").get<std::string>(), name,
                   CsvNumber(m.value("mean", json())), CsvNumber(m.value("std", json())),
                   ci.is_array() && ci.size() == 2 ? CsvNumber(ci[0]) : "",
                   ci.is_array() && ci.size() == 2 ? CsvNumber(ci[1]) : "",
                   m.contains("n") && m.at("n").is_number() ? m.at("n").dump() : "",
                   text("ci_method"), text("ci_of"), count("n_seeds"), count("n_distinct"), bound});
    }
  }
  return out;
}

std::string CellsCsv(const Results& r) {
  std::set<std::string> present;
  for (const json& c : r.cells) {
    if (!c.at("metrics").contains("summary")) continue;
    for (const auto& [name, v] : c.at("metrics").at("summary").items()) {
      if (v.is_number()) present.insert(name);
    }
  }
  std::vector<std::string> metrics(present.begin(), present.end());
  SortMetrics(&metrics);
  std::vector<std::string> head = {"id",    "robot", "method", "load",
                                   "noise", "seed",  "status", "cpu_s"};
  head.insert(head.end(), metrics.begin(), metrics.end());
  std::string out = Line(head);
  for (const json& c : r.cells) {
    const json& l = c.at("labels");
    std::vector<std::string> row = {c.at("id").get<std::string>(),
                                    l.at("robot").get<std::string>(),
                                    l.at("method").get<std::string>(),
                                    l.at("load").get<std::string>(),
                                    l.at("noise").get<std::string>(),
                                    c.at("seed").dump(),
                                    c.at("status").get<std::string>(),
                                    c.contains("timing") && c.at("timing").is_object()
                                        ? CsvNumber(c.at("timing").value("cpu_s", json()))
                                        : ""};
    const json summary = c.at("metrics").value("summary", json::object());
    for (const std::string& m : metrics) row.push_back(CsvNumber(summary.value(m, json())));
    out += Line(row);
  }
  return out;
}

}  // namespace adb::report::internal
