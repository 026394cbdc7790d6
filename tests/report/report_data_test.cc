// The report's building blocks: anchors, short method labels, the CSV downloads.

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

}  // namespace
}  // namespace adb::report::internal
