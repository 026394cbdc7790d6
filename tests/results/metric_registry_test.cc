// Tests for results/metric_registry.h, and that the result schema lists the same metrics.

#include "results/metric_registry.h"

#include <gtest/gtest.h>

#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "common/json_io.h"

namespace adb::results {
namespace {

using nlohmann::json;

TEST(MetricRegistryTest, NamesAreUniqueAndEveryEntryIsComplete) {
  std::set<std::string_view> names;
  for (const MetricInfo& m : Metrics()) {
    EXPECT_TRUE(names.insert(m.name).second) << m.name;
    EXPECT_FALSE(m.title.empty()) << m.name;
    EXPECT_FALSE(m.cell_reduction.empty()) << m.name;
    EXPECT_FALSE(m.definition.empty()) << m.name;
    EXPECT_EQ(FindMetric(m.family ? std::string(m.name) + "x" : std::string(m.name)), &m) << m.name;
  }
}

TEST(MetricRegistryTest, DirectionsOfTheHarnessMetrics) {
  for (const char* lower :
       {"nmse", "feedback_ratio", "tracking_error", "task_space_error", "adaptation_time",
        "adaptation_censored", "mass_nmse", "load_param_nmse.m", "estimate_settling_time"}) {
    EXPECT_EQ(MetricDirection(lower), Direction::kLowerBetter) << lower;
  }
  for (const char* higher :
       {"context_accuracy", "context_accuracy_smoothed", "context_accuracy_viterbi",
        "context_accuracy_online2", "separation_accuracy"}) {
    EXPECT_EQ(MetricDirection(higher), Direction::kHigherBetter) << higher;
  }
  EXPECT_EQ(MetricDirection("no_such_metric"), Direction::kNone);
  EXPECT_STREQ(ToString(Direction::kHigherBetter), "higher");
}

TEST(MetricRegistryTest, EveryMetricStatesItsDomain) {
  for (const MetricInfo& m : Metrics()) EXPECT_NE(m.domain, Domain::kUnstated) << m.name;
  // times and counts may be 0; errors and nMSE are positive; shares and accuracies in [0, 1]
  for (const char* name : {"adaptation_time", "adaptation_censored", "estimate_settling_time"})
    EXPECT_EQ(MetricDomain(name), Domain::kNonNegative) << name;
  for (const char* name : {"nmse", "tracking_error", "task_space_error", "mass_nmse",
                           "mass_nmse_smoothed", "load_param_nmse.m"})
    EXPECT_EQ(MetricDomain(name), Domain::kPositive) << name;
  for (const char* name : {"feedback_ratio", "context_accuracy", "context_accuracy_viterbi",
                           "context_accuracy_online2", "separation_accuracy"})
    EXPECT_EQ(MetricDomain(name), Domain::kUnitInterval) << name;
  EXPECT_EQ(MetricDomain("no_such_metric"), Domain::kReal);
  EXPECT_STREQ(ToString(Domain::kUnitInterval), "unit interval");
}

TEST(MetricRegistryTest, FamiliesTitlesUnitsAndScales) {
  // an exact entry wins over its family
  EXPECT_EQ(FindMetric("context_accuracy_viterbi")->name, "context_accuracy_viterbi");
  EXPECT_EQ(FindMetric("context_accuracy_forward")->name, "context_accuracy_");
  EXPECT_EQ(FindMetric("context_accuracy_"), nullptr);  // a family needs a suffix
  EXPECT_EQ(FindMetric("load_param_nmse."), nullptr);
  const MetricInfo* p = FindMetric("load_param_nmse.m_cx");
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->group_reduction, GroupReduction::kRatioOverTrials);
  EXPECT_EQ(p->scope, Scope::kPerParameter);
  EXPECT_EQ(FindMetric("nmse")->group_reduction, GroupReduction::kMeanStudentT);
  EXPECT_EQ(FindMetric("adaptation_time")->scope, Scope::kPerSwitch);

  EXPECT_EQ(MetricTitle("context_accuracy_viterbi"), "context accuracy (Viterbi)");
  EXPECT_EQ(MetricTitle("load_param_nmse.m_cx"), "load parameter nMSE (m_cx)");
  EXPECT_EQ(MetricTitle("mystery"), "mystery");
  EXPECT_EQ(MetricAxisTitle("tracking_error"), "tracking error [rad\u00b2]");
  EXPECT_EQ(MetricAxisTitle("nmse"), "nMSE");
  EXPECT_EQ(MetricAxisTitle("adaptation_time"), "adaptation time [s]");
  EXPECT_TRUE(MetricLogScale("nmse"));
  EXPECT_FALSE(MetricLogScale("feedback_ratio"));
  EXPECT_FALSE(MetricLogScale("mystery"));
  EXPECT_EQ(MetricRank("nmse"), 0u);
  EXPECT_LT(MetricRank("nmse"), MetricRank("tracking_error"));
  EXPECT_EQ(MetricRank("mystery"), Metrics().size());
}

// the JSON pattern of a family: "^" + the prefix with regex characters escaped + ".+$"
std::string FamilyPattern(std::string_view prefix) {
  std::string out = "^";
  for (const char c : prefix) {
    if (c == '.') out += '\\';
    out += c;
  }
  return out + ".+$";
}

TEST(MetricRegistryTest, TheCellSchemaListsExactlyTheRegistry) {
  const json schema = ReadJsonFile("assets/schema/cell.schema.json");
  const json& summary = schema.at("properties").at("metrics").at("properties").at("summary");
  std::map<std::string, std::string> listed, patterns;
  for (const auto& [name, p] : summary.at("properties").items()) {
    listed[name] = p.value("description", "");
  }
  for (const auto& [pattern, p] : summary.at("patternProperties").items()) {
    patterns[pattern] = p.value("description", "");
  }
  std::map<std::string, std::string> want, want_patterns;
  for (const MetricInfo& m : Metrics()) {
    (m.family ? want_patterns[FamilyPattern(m.name)] : want[std::string(m.name)]) =
        std::string(m.definition);
  }
  EXPECT_EQ(listed, want);
  EXPECT_EQ(patterns, want_patterns);
  // the summary schema says where the names come from
  const json sum_schema = ReadJsonFile("assets/schema/summary.schema.json");
  const std::string description = sum_schema.at("properties")
                                      .at("groups")
                                      .at("items")
                                      .at("properties")
                                      .at("metrics")
                                      .at("description");
  for (const MetricInfo& m : Metrics()) {
    EXPECT_NE(description.find(std::string(m.name)), std::string::npos) << m.name;
  }
}

}  // namespace
}  // namespace adb::results
