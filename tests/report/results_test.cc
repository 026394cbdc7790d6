// Tests for report/results.cc and the metric directions of report/html_report.cc.

#include "report/results.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "report/html_report.h"

namespace adb::report {
namespace {

nlohmann::json ValidCell() {
  return nlohmann::json::parse(R"({
    "schema_version": 1, "id": "0123456789abcdef",
    "labels": {"robot": "arm3", "method": "pd", "load": "static_1kg", "noise": "0"},
    "seed": 1,
    "config": {"robot": {}, "method": {}, "load": {}, "noise": {}, "seed": 1, "episode": {}},
    "status": "ok", "error": null,
    "metrics": {"summary": {"nmse": null, "tracking_error": 0.1}, "per_iteration": [], "segments": []},
    "series": {"t": []}, "timing": {},
    "meta": {"adaptbench_version": "0.1.0", "schema_version": 1, "git": {"commit": null, "dirty": null},
             "compiler": "GNU", "cxx_flags": "", "build_type": "Release", "host": null, "cpu": null,
             "start_time": "2026-01-01T00:00:00Z", "duration_s": 1.0},
    "snapshots": [{"file": "snapshots/0123456789abcdef/00_start.png", "t": 0, "label": "start"}]
  })");
}

// the first problem ValidateCell reports, or "" when there is none
std::string FirstProblem(const nlohmann::json& cell) {
  const std::vector<std::string> p = ValidateCell(cell);
  return p.empty() ? "" : p.front();
}

TEST(ResultsTest, ValidCellPasses) { EXPECT_EQ(FirstProblem(ValidCell()), ""); }

TEST(ResultsTest, ProblemsNameTheJsonPath) {
  nlohmann::json c = ValidCell();
  c.erase("status");
  EXPECT_EQ(FirstProblem(c), "/status: missing (required)");

  c = ValidCell();
  c["labels"]["robot"] = 3;
  EXPECT_EQ(FirstProblem(c), "/labels/robot: must be a string, got 3");

  c = ValidCell();
  c["metrics"]["summary"]["nmse"] = "big";
  EXPECT_EQ(FirstProblem(c), "/metrics/summary/nmse: must be a number or null, got \"big\"");

  c = ValidCell();
  c["schema_version"] = 2;
  EXPECT_NE(FirstProblem(c).find("/schema_version: 2 is not supported"), std::string::npos);

  c = ValidCell();
  c["status"] = "failed";  // a failed cell carries its error message
  EXPECT_EQ(FirstProblem(c), "/error: must be a string when status is not \"ok\"");

  c = ValidCell();
  c["id"] = "XYZ";
  EXPECT_NE(FirstProblem(c).find("/id: must be 16 lowercase hex digits"), std::string::npos);

  c = ValidCell();
  c["snapshots"][0].erase("file");
  EXPECT_EQ(FirstProblem(c), "/snapshots/0/file: missing (required)");

  c = ValidCell();
  c["meta"]["duration_s"] = -1;
  EXPECT_EQ(FirstProblem(c), "/meta/duration_s: must be a non-negative number, got -1");
}

TEST(ResultsTest, MetricDirections) {
  for (const char* lower : {"nmse", "feedback_ratio", "tracking_error", "task_space_error", "adaptation_time"}) {
    EXPECT_TRUE(LowerIsBetter(lower)) << lower;
  }
  for (const char* higher : {"context_accuracy", "context_accuracy_smoothed", "context_accuracy_viterbi",
                             "separation_accuracy"}) {
    EXPECT_FALSE(LowerIsBetter(higher)) << higher;
  }
}

}  // namespace
}  // namespace adb::report
