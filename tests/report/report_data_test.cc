// The report's building blocks: anchors, short method labels, the CSV downloads, the bounds
// every section reads (and the headline that must never call one the best learned method).

#include "report/report_data.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace adb::report::internal {
namespace {

TEST(ReportDataTest, AnchorsAreStableIdsThatSeparateTheirParts) {
  const std::string a = Anchor("row", {"arm3", "lwpr", "a b<c>", "0"});
  EXPECT_EQ(a, Anchor("row", {"arm3", "lwpr", "a b<c>", "0"}));
  EXPECT_EQ(a.rfind("row-", 0), 0u);
  EXPECT_EQ(a.find_first_not_of("row-0123456789abcdef"), std::string::npos) << a;
  EXPECT_NE(Anchor("row", {"ab", "c"}), Anchor("row", {"a", "bc"}));
  EXPECT_NE(Anchor("row", {"ab"}), Anchor("switch", {"ab"}));
}

TEST(ReportDataTest, ShortLabelsKeepTheParametersThatDiffer) {
  const std::vector<std::string> labels = {
      R"(augmented[contexts=["a","b"],control=feedback,temporal=kalman])",
      R"(augmented[contexts=["a","b"],control=feedback,temporal=none])",
      R"(augmented[contexts=["a","b"],control=augmented,temporal=kalman])",
      "lwpr",
      "multi-model[temporal=hmm]",
      "pidm hand"};
  const auto s = ShortMethodLabels(labels);
  EXPECT_EQ(s.at(labels[0]), "augmented[control=feedback,temporal=kalman]");
  EXPECT_EQ(s.at(labels[1]), "augmented[control=feedback,temporal=none]");
  EXPECT_EQ(s.at(labels[2]), "augmented[control=augmented,temporal=kalman]");
  EXPECT_EQ(s.at("lwpr"), "lwpr");
  // alone of its name, a label keeps every parameter
  EXPECT_EQ(s.at("multi-model[temporal=hmm]"), "multi-model[temporal=hmm]");
  EXPECT_EQ(s.at("pidm hand"), "pidm hand");
  // a comma inside a value does not split it
  const auto t = ShortMethodLabels({"m[x=[1,2],y=1]", "m[x=[1,2],y=2]"});
  EXPECT_EQ(t.at("m[x=[1,2],y=1]"), "m[y=1]");
  // the vega expression maps only the labels it shortens
  const std::string e = ShortLabelExpr(labels);
  EXPECT_NE(e.find("augmented[control=feedback,temporal=none]"), std::string::npos);
  EXPECT_EQ(e.find("\"lwpr\""), std::string::npos);
  EXPECT_EQ(ShortLabelExpr({"pd", "lwpr"}), "datum.label");
}

// one cell and summary group per method: `costs` as the cell records them, `error` its tracking
// error
Results BoundsResults() {
  Results r;
  r.summary = {{"groups", json::array()}};
  struct M {
    std::string label, name;
    json costs;
    double error;
  };
  const std::vector<M> methods = {
      {"pd", "pd", {{"privileged", false}, {"feedback_only", true}}, 1e-2},
      {"oracle",
       "oracle",
       {{"privileged", true}, {"privileged_by", "true dynamics and payloads"}},
       1e-7},
      {"spgp-test",
       "spgp-test",
       {{"privileged", true}, {"privileged_by", "data of the test condition"}},
       1e-6},
      {"mm[models=true]",
       "multi-model",
       {{"privileged", true}, {"privileged_by", "true dynamics per context"}},
       1e-5},
      {"lwpr", "lwpr", {{"privileged", false}, {"feedback_only", false}}, 1e-4},
      {"pidm", "pidm", {{"privileged", false}, {"feedback_only", false}}, 1e-3}};
  for (const M& m : methods) {
    r.cells.push_back(
        {{"id", m.label},
         {"seed", 1},
         {"status", "ok"},
         {"labels", {{"robot", "arm3"}, {"method", m.label}, {"load", "l"}, {"noise", "0"}}},
         {"config", {{"method", {{"name", m.name}}}, {"noise", {{"q", 0.0}}}}},
         {"metrics", {{"summary", {{"tracking_error", m.error}}}}},
         {"costs", m.costs}});
    r.summary["groups"].push_back(
        {{"robot", "arm3"},
         {"method", m.label},
         {"load", "l"},
         {"noise", "0"},
         {"cells", {{"ok", 1}, {"diverged", 0}, {"failed", 0}}},
         {"metrics", {{"tracking_error", {{"mean", m.error}, {"n", 1}, {"ci95", nullptr}}}}}});
  }
  return r;
}

TEST(ReportDataTest, BoundsComeFromTheCellsWhateverTheName) {
  const Results r = BoundsResults();
  const ReportData d(r, nullptr, "cells/");
  EXPECT_EQ(d.Bound("pd").kind, results::BoundKind::kFeedbackOnly);
  EXPECT_EQ(d.Bound("oracle").kind, results::BoundKind::kPrivileged);
  EXPECT_TRUE(d.IsBound("spgp-test"));
  EXPECT_TRUE(d.IsBound("mm[models=true]"));
  EXPECT_FALSE(d.IsBound("lwpr"));
  EXPECT_FALSE(d.IsBound("pidm"));
  EXPECT_EQ(d.BoundAttrs("spgp-test"),
            " data-bound=\"privileged\" data-bound-label=\"privileged: data of the test "
            "condition\"");
  EXPECT_EQ(d.BoundAttrs("lwpr"), "");
  EXPECT_NE(d.BoundTag("pd").find("feedback only"), std::string::npos);
  // summary.csv says which groups are bounds: its last column
  const std::string csv = SummaryCsv(r);
  auto bound_column = [&](const std::string& method) {
    const std::size_t at = csv.find("\r\narm3," + method + ",");
    if (at == std::string::npos) return std::string("(no row)");
    const std::size_t end = csv.find("\r\n", at + 2);
    const std::string line = csv.substr(at + 2, end - at - 2);
    return line.substr(line.rfind(',') + 1);
  };
  EXPECT_EQ(bound_column("spgp-test"), "privileged") << csv;
  EXPECT_EQ(bound_column("mm[models=true]"), "privileged");
  EXPECT_EQ(bound_column("pd"), "feedback-only");
  EXPECT_EQ(bound_column("lwpr"), "");
}

// Labels that a spreadsheet would run as formulas are quoted with a leading ', numbers (a
// negative one too) stay numbers, and no control character is written
TEST(ReportDataTest, CsvCellsAreSpreadsheetSafe) {
  Results r = BoundsResults();
  r.cells[0]["labels"]["load"] = "=cmd|' /C calc'!A0";
  r.cells[0]["labels"]["noise"] = "@SUM(1)\x1b[2J";
  r.cells[0]["metrics"]["summary"]["tracking_error"] = -0.25;
  r.cells[1]["labels"]["load"] = "-1";
  r.cells[1]["labels"]["noise"] = "+1-2";
  r.cells[2]["labels"]["load"] = "\tx";
  const std::string cells = CellsCsv(r);
  EXPECT_NE(cells.find(",'=cmd|' /C calc'!A0,'@SUM(1)\\x1b[2J,"), std::string::npos) << cells;
  EXPECT_NE(cells.find(",-0.25\r\n"), std::string::npos) << cells;
  EXPECT_NE(cells.find(",-1,'+1-2,"), std::string::npos) << cells;
  EXPECT_NE(cells.find(",'\\tx,"), std::string::npos) << cells;
  EXPECT_EQ(cells.find('\x1b'), std::string::npos);
  r.summary["groups"][0]["load"] = "+HYPERLINK(\"http://e\")";
  r.summary["groups"][0]["metrics"]["tracking_error"]["mean"] = -3.5;
  const std::string summary = SummaryCsv(r);
  EXPECT_NE(summary.find(",\"'+HYPERLINK(\"\"http://e\"\")\",0,tracking_error,-3.5,"),
            std::string::npos)
      << summary;
}

// the privileged methods have the smallest errors: the best learned method is still lwpr, the
// next pidm, and the privileged ones are listed as bounds
TEST(ReportDataTest, HeadlineNeverCallsABoundTheBestLearnedMethod) {
  const Results r = BoundsResults();
  const ReportData d(r, nullptr, "cells/");
  const std::string h = HeadlineHtml(d, 0, 0);
  EXPECT_NE(h.find("data-best=\"lwpr\""), std::string::npos) << h;
  EXPECT_NE(h.find("data-bounds=\"3\""), std::string::npos) << h;
  for (const char* bound : {"oracle", "spgp-test", "mm[models=true]"}) {
    EXPECT_NE(h.find(std::string("class=\"bound-line\" data-method=\"") + bound + "\""),
              std::string::npos)
        << bound;
  }
}

}  // namespace
}  // namespace adb::report::internal
