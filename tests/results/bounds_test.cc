// Tests for results/bounds.cc: a method is a bound when its cells say so (costs.privileged,
// costs.feedback_only), whatever its name; cells without those fields fall back on the name.

#include "results/bounds.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace adb::results {
namespace {

using nlohmann::json;

json Costs(bool privileged, json privileged_by = nullptr, json feedback_only = false) {
  json c = {{"labeled", false},
            {"online", false},
            {"privileged", privileged},
            {"models", 0},
            {"parameters", 0}};
  if (!privileged_by.is_null() || privileged) c["privileged_by"] = privileged_by;
  if (!feedback_only.is_null()) c["feedback_only"] = feedback_only;
  return c;
}

json Cell(const std::string& label, const std::string& name, const json& costs) {
  json cell = {{"labels", {{"robot", "arm3"}, {"method", label}, {"load", "l"}, {"noise", "0"}}},
               {"config", {{"method", {{"name", name}}}}}};
  if (!costs.is_null()) cell["costs"] = costs;
  return cell;
}

TEST(BoundsTest, PrivilegedCellsAreBoundsWhateverTheirName) {
  // a learned method's name with a privileged variant (true models) is a bound
  const MethodBound b = CellBound(
      Cell("multi-model[models=true]", "multi-model", Costs(true, "true dynamics per context")));
  EXPECT_EQ(b.kind, BoundKind::kPrivileged);
  EXPECT_EQ(b.what, "true dynamics per context");
  EXPECT_EQ(b.Label(), "privileged: true dynamics per context");
  EXPECT_STREQ(b.Id(), "privileged");
  EXPECT_TRUE(b.is_bound());
  // spgp-test (data of the test condition) and adaptive-analytic (true regressor)
  EXPECT_TRUE(CellBound(Cell("spgp-test", "spgp-test", Costs(true, "data of the test condition")))
                  .is_bound());
  EXPECT_TRUE(CellBound(Cell("aa", "adaptive-analytic", Costs(true, "true analytic regressor")))
                  .is_bound());
  // privileged without saying what
  const MethodBound bare = CellBound(Cell("x", "x", Costs(true)));
  EXPECT_EQ(bare.kind, BoundKind::kPrivileged);
  EXPECT_EQ(bare.Label(), "privileged");
}

TEST(BoundsTest, LearnedCellsAreNotBoundsWhateverTheirName) {
  const MethodBound lwpr = CellBound(Cell("lwpr", "lwpr", Costs(false)));
  EXPECT_EQ(lwpr.kind, BoundKind::kNone);
  EXPECT_FALSE(lwpr.is_bound());
  EXPECT_EQ(lwpr.Label(), "");
  EXPECT_STREQ(lwpr.Id(), "");
  // costs that say neither privileged nor feedback only: learned even when named oracle or pd
  EXPECT_FALSE(CellBound(Cell("oracle", "oracle", Costs(false))).is_bound());
  EXPECT_FALSE(CellBound(Cell("pd", "pd", Costs(false))).is_bound());
}

TEST(BoundsTest, FeedbackOnlyFromTheCosts) {
  const MethodBound pd = CellBound(Cell("my pd", "pd", Costs(false, nullptr, true)));
  EXPECT_EQ(pd.kind, BoundKind::kFeedbackOnly);
  EXPECT_EQ(pd.Label(), "feedback only");
  EXPECT_STREQ(pd.Id(), "feedback-only");
  // a method of any name that declares it
  EXPECT_EQ(CellBound(Cell("p", "plain-feedback", Costs(false, nullptr, true))).kind,
            BoundKind::kFeedbackOnly);
}

TEST(BoundsTest, OlderCellsFallBackOnTheName) {
  // costs without feedback_only: pd by name
  EXPECT_EQ(CellBound(Cell("pd", "pd", Costs(false, nullptr, nullptr))).kind,
            BoundKind::kFeedbackOnly);
  EXPECT_EQ(CellBound(Cell("lwpr", "lwpr", Costs(false, nullptr, nullptr))).kind, BoundKind::kNone);
  // no costs at all: pd and oracle by name
  EXPECT_EQ(CellBound(Cell("pd", "pd", nullptr)).kind, BoundKind::kFeedbackOnly);
  EXPECT_EQ(CellBound(Cell("o", "oracle", nullptr)).kind, BoundKind::kPrivileged);
  EXPECT_EQ(CellBound(Cell("lwpr", "lwpr", nullptr)).kind, BoundKind::kNone);
  EXPECT_EQ(BoundByName("oracle").Label(), "privileged: true dynamics");
}

TEST(BoundsTest, AMethodIsABoundWhenAnyOfItsCellsIs) {
  const std::vector<json> cells = {
      Cell("mm", "multi-model", Costs(false)),
      Cell("mm", "multi-model", Costs(true, "true dynamics per context")),
      Cell("mm", "multi-model", Costs(true, "true payload mass")),
      Cell("mm", "multi-model", Costs(true, "true dynamics per context")),
      Cell("lwpr", "lwpr", Costs(false)),
      Cell("pd", "pd", Costs(false, nullptr, true)),
  };
  const auto bounds = MethodBounds(cells);
  ASSERT_EQ(bounds.size(), 3u);
  EXPECT_EQ(bounds.at("mm").kind, BoundKind::kPrivileged);
  EXPECT_EQ(bounds.at("mm").what, "true dynamics per context; true payload mass");
  EXPECT_FALSE(bounds.at("lwpr").is_bound());
  EXPECT_EQ(bounds.at("pd").kind, BoundKind::kFeedbackOnly);
  // privileged wins over feedback only, either way round
  const MethodBound p{BoundKind::kPrivileged, "x"}, f{BoundKind::kFeedbackOnly, ""};
  EXPECT_EQ(CombineBounds(p, f).kind, BoundKind::kPrivileged);
  EXPECT_EQ(CombineBounds(f, p).kind, BoundKind::kPrivileged);
  EXPECT_EQ(CombineBounds(MethodBound{}, f).kind, BoundKind::kFeedbackOnly);
}

}  // namespace
}  // namespace adb::results
