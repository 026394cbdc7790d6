// Tests for results/document.h: the cell, summary and sweep.json documents.

#include "results/document.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/config_error.h"
#include "common/json_io.h"

namespace adb::results {
namespace {

using nlohmann::json;

json ValidCell() {
  return json::parse(R"({
    "schema_version": 3, "id": "0123456789abcdef",
    "labels": {"robot": "arm3", "method": "pd", "load": "static_1kg", "noise": "0"},
    "seed": 1,
    "config": {"robot": {}, "method": {}, "load": {}, "noise": {}, "seed": 1, "episode": {}},
    "status": "ok", "error": null,
    "metrics": {"summary": {"nmse": null, "tracking_error": 0.1}, "per_iteration": [], "segments": []},
    "series": {"t": []}, "timing": {},
    "meta": {"adaptbench_version": "0.1.0", "schema_version": 3, "git": {"commit": null, "dirty": null},
             "compiler": "GNU", "cxx_flags": "", "build_type": "Release", "host": null, "cpu": null,
             "start_time": "2026-01-01T00:00:00Z", "duration_s": 1.0},
    "snapshots": [{"file": "snapshots/0123456789abcdef/00_start.png", "t": 0, "label": "start"}]
  })");
}

// the first problem ValidateCell reports, or "" when there is none
std::string FirstProblem(const json& cell) {
  const std::vector<std::string> p = ValidateCell(cell);
  return p.empty() ? "" : p.front();
}

// the message of the ConfigError `f` throws, or "no error"
template <typename F>
std::string ErrorOf(F f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(CellDocumentTest, ValidCellPasses) { EXPECT_EQ(FirstProblem(ValidCell()), ""); }

TEST(CellDocumentTest, ProblemsNameTheJsonPath) {
  json c = ValidCell();
  c.erase("status");
  EXPECT_EQ(FirstProblem(c), "/status: missing (required)");

  c = ValidCell();
  c["labels"]["robot"] = 3;
  EXPECT_EQ(FirstProblem(c), "/labels/robot: must be a string, got 3");

  c = ValidCell();
  c["metrics"]["summary"]["nmse"] = "big";
  EXPECT_EQ(FirstProblem(c), "/metrics/summary/nmse: must be a number or null, got \"big\"");

  c = ValidCell();
  c["metrics"].erase("summary");
  EXPECT_EQ(FirstProblem(c), "/metrics/summary: missing (required for an ok cell)");

  c = ValidCell();
  c["schema_version"] = 1;
  EXPECT_EQ(FirstProblem(c),
            "/schema_version: 1 is not supported (this adaptbench reads version 3)");

  c = ValidCell();
  c["status"] = "failed";  // a failed cell carries its error message
  EXPECT_EQ(FirstProblem(c), "/error: must be a string when status is not \"ok\"");

  c = ValidCell();
  c["id"] = "XYZ";
  EXPECT_EQ(FirstProblem(c), "/id: must be 16 lowercase hex digits, got \"XYZ\"");

  c = ValidCell();
  c["snapshots"][0].erase("file");
  EXPECT_EQ(FirstProblem(c), "/snapshots/0/file: missing (required)");

  c = ValidCell();
  c["meta"]["duration_s"] = -1;
  EXPECT_EQ(FirstProblem(c), "/meta/duration_s: must be a non-negative number, got -1");

  c = ValidCell();
  c["metrics"]["estimates"] = 3;
  EXPECT_EQ(FirstProblem(c), "/metrics/estimates: must be an object, got 3");
}

TEST(CellDocumentTest, FromJsonThrowsTheFirstProblemWithFileAndPath) {
  json c = ValidCell();
  c["labels"]["robot"] = 3;
  c["seed"] = -1;
  EXPECT_EQ(ErrorOf([&] { CellDocument::FromJson(c, "x.json"); }),
            "x.json: /labels/robot: must be a string, got 3 (and 1 more problems)");
}

TEST(CellDocumentTest, RoundTripKeepsEveryField) {
  json c = ValidCell();
  c["filmstrip"] = "snapshots/0123456789abcdef/filmstrip.png";
  c["series"]["estimates"] = {{"mass", {{"unit", "kg"}, {"estimate", {1.0}}, {"truth", {1.0}}}}};
  const CellDocument d = CellDocument::FromJson(c, "x.json");
  EXPECT_EQ(d.id, "0123456789abcdef");
  EXPECT_EQ(d.labels, (CellLabels{"arm3", "pd", "static_1kg", "0"}));
  EXPECT_EQ(d.seed, 1u);
  EXPECT_EQ(d.status, "ok");
  EXPECT_FALSE(d.error.has_value());
  EXPECT_EQ(d.metrics.at("summary").at("tracking_error"), 0.1);
  EXPECT_EQ(d.ToJson(), c);
  EXPECT_EQ(d.SnapshotFiles("x.json"),
            (std::vector<std::string>{"snapshots/0123456789abcdef/00_start.png",
                                      "snapshots/0123456789abcdef/filmstrip.png"}));
}

TEST(CellDocumentTest, EmptyOptionalPartsAreNotWritten) {
  json c = ValidCell();
  c.erase("snapshots");
  const CellDocument d = CellDocument::FromJson(c, "x.json");
  const json out = d.ToJson();
  EXPECT_FALSE(out.contains("snapshots"));
  EXPECT_FALSE(out.contains("filmstrip"));
  EXPECT_EQ(out, c);
}

TEST(CellDocumentTest, SnapshotOutsideSnapshotsIsRefused) {
  CellDocument d = CellDocument::FromJson(ValidCell(), "x.json");
  d.filmstrip = "../etc/passwd";
  EXPECT_NE(ErrorOf([&] { d.SnapshotFiles("x.json"); }).find("x.json: /snapshots: not a file"),
            std::string::npos);
}

// a real cell of the smoke sweep (assets/sweeps/smoke.json) reads back into the same bytes
TEST(CellDocumentTest, RealSmokeCellRoundTripsByteForByte) {
  const std::string file = "tests/testdata/results/smoke_cell.json";
  const std::string text = ReadTextFile(file);
  const CellDocument d = CellDocument::FromJson(json::parse(text), file);
  EXPECT_EQ(d.ToJson().dump(1) + "\n", text);
  EXPECT_EQ(d.labels, (CellLabels{"arm3", "pd", "static_1kg", "0"}));
  EXPECT_EQ(d.seed, 2u);
  EXPECT_TRUE(d.metrics.at("summary").at("tracking_error").is_number());
}

// the one message a document of another schema version gets, whatever the document
TEST(SchemaVersionTest, EveryDocumentRefusesAnotherVersionWithTheSameMessage) {
  const std::string want =
      "f.json: /schema_version: 99 is not supported (this adaptbench "
      "reads version 3)";
  json cell = ValidCell();
  cell["schema_version"] = 99;
  EXPECT_EQ(ErrorOf([&] { CheckSchemaVersion(cell, "f.json"); }), want);
  EXPECT_EQ(ErrorOf([&] { CellDocument::FromJson(cell, "f.json"); }), want);
  const json summary = {{"schema_version", 99}, {"groups", json::array()}};
  EXPECT_EQ(ErrorOf([&] { SummaryDocument::FromJson(summary, "f.json"); }), want);
  const json index = {{"schema_version", 99}, {"grid", json::array()}, {"cells", json::array()}};
  EXPECT_EQ(ErrorOf([&] { SweepIndex::FromJson(index, "f.json"); }), want);
  EXPECT_EQ(ErrorOf([&] {
              CheckSchemaVersion(json{{"schema_version", "1"}}, "f.json");
            }),
            "f.json: /schema_version: \"1\" is not supported (this adaptbench reads version 3)");
  EXPECT_EQ(ErrorOf([&] { CheckSchemaVersion(json::object(), "f.json"); }),
            "f.json: /schema_version: missing (required)");
  EXPECT_EQ(ErrorOf([&] {
              CheckSchemaVersion(json{{"schema_version", 3}}, "f.json");
            }),
            "no error");
}

TEST(SummaryDocumentTest, RoundTripAndChecks) {
  SummaryDocument s;
  s.sweep = "smoke";
  s.sweep_id = "0123456789abcdef";
  s.total = 3;
  s.ok = 2;
  s.failed = 1;
  s.failed_cells.push_back({"00000000000000aa", {"arm3", "pd", "a", "0"}, 3, "boom"});
  SummaryGroup g{{"arm3", "pd", "a", "0"}, 2, 0, 1, {1, 2, 3}, {}};
  GroupMetric nmse;
  nmse.mean = 0.5;
  nmse.std = 0.1;
  nmse.ci95 = std::make_pair(0.4, 0.6);
  nmse.n = 2;
  nmse.ci_method = "student_t_log";
  nmse.ci_of = "geometric_mean";
  nmse.n_seeds = 2;
  nmse.n_distinct = 2;
  g.metrics["nmse"] = nmse;
  GroupMetric ratio;
  ratio.mean = 0.3;
  ratio.std.reset();
  ratio.n = 3;
  ratio.ci_note = "n too small";
  ratio.n_seeds = ratio.n_distinct = 3;
  g.metrics["load_param_nmse.m"] = ratio;
  s.groups.push_back(g);
  const json j = s.ToJson();
  EXPECT_EQ(j.at("groups")[0].at("metrics").at("nmse"),
            json::parse(R"({"mean": 0.5, "std": 0.1, "ci95": [0.4, 0.6],
                            "ci_method": "student_t_log", "ci_of": "geometric_mean", "n": 2,
                            "n_seeds": 2, "n_distinct": 2})"));
  EXPECT_EQ(j.at("groups")[0].at("metrics").at("load_param_nmse.m"),
            json::parse(R"({"mean": 0.3, "std": null, "ci95": null, "ci_method": null,
                            "ci_note": "n too small", "n": 3, "n_seeds": 3, "n_distinct": 3})"));
  EXPECT_EQ(j.at("failed")[0].at("error"), "boom");
  EXPECT_EQ(SummaryDocument::FromJson(j, "s.json").ToJson(), j);

  json bad = j;
  bad["groups"][0]["metrics"]["nmse"]["ci95"] = {1.0};
  EXPECT_EQ(ErrorOf([&] { SummaryDocument::FromJson(bad, "s.json"); }),
            "s.json: /groups/0/metrics/nmse/ci95: must be [low, high] or null: invalid summary");
  bad = j;
  bad.erase("groups");
  EXPECT_EQ(ErrorOf([&] { SummaryDocument::FromJson(bad, "s.json"); }),
            "s.json: /groups: missing (required): invalid summary");
}

TEST(SweepIndexTest, RoundTripOptionalPartsAndChecks) {
  SweepIndex s;
  s.adaptbench_version = "0.1.0";
  s.sweep_id = "0123456789abcdef";
  s.sweep = {{"name", "smoke"}};
  s.grid = json::array({{{"id", "00000000000000aa"}}});
  s.cells = {"00000000000000aa"};
  json j = s.ToJson();
  EXPECT_FALSE(j.contains("start_time"));
  EXPECT_FALSE(j.contains("merged_from"));
  EXPECT_EQ(SweepIndex::FromJson(j, "i.json").ToJson(), j);
  EXPECT_EQ(SweepIndex::FromJson(j, "i.json").SweepName(), "smoke");
  s.start_time = "2026-01-01T00:00:00.000Z";
  s.meta = {{"host", "h"}};
  EXPECT_EQ(s.ToJson().at("start_time"), "2026-01-01T00:00:00.000Z");

  s.sweep = nullptr;
  s.merged_from = json::array({{{"sweep", {{"name", "b"}}}}, {{"sweep", {{"name", "a"}}}}});
  EXPECT_EQ(s.SweepName(), "a+b");

  j["cells"] = {3};
  EXPECT_EQ(ErrorOf([&] { SweepIndex::FromJson(j, "i.json"); }),
            "i.json: /cells/0: must be a string, got 3");
  j.erase("grid");
  EXPECT_EQ(ErrorOf([&] { SweepIndex::FromJson(j, "i.json"); }),
            "i.json: /grid: missing or not an array");
}

// the costs of a cell: optional, checked when present, kept by a round trip
TEST(CellDocumentTest, CostsAreOptionalCheckedAndKept) {
  json c = ValidCell();
  c["costs"] = json::parse(R"({
    "labeled_data": {"periods": 3, "seconds": 12, "conditions": 3},
    "unlabeled_data": {"periods": 0, "seconds": 0},
    "labeled": true, "online": true, "privileged": false, "models": 3, "parameters": 1200,
    "cpu": {"training_s": 1.5, "test_s": 2.0, "test_steps": 8000, "test_per_step_us": 250}})");
  EXPECT_EQ(FirstProblem(c), "");
  const CellDocument d = CellDocument::FromJson(c, "x.json");
  EXPECT_EQ(d.costs.at("models"), 3);
  EXPECT_EQ(d.ToJson(), c);
  json bad = c;
  bad["costs"]["cpu"]["test_s"] = -1;
  EXPECT_EQ(FirstProblem(bad), "/costs/cpu/test_s: must be a non-negative number, got -1");
  bad = c;
  bad["costs"].erase("labeled_data");
  EXPECT_EQ(FirstProblem(bad), "/costs/labeled_data: missing (required)");
  bad = c;
  bad["costs"] = "cheap";
  EXPECT_EQ(FirstProblem(bad), "/costs: must be an object or null, got \"cheap\"");
  c.erase("costs");
  EXPECT_FALSE(CellDocument::FromJson(c, "x.json").ToJson().contains("costs"));
}

// not-applicable groups: written only when there are any, counted apart from the cells
TEST(SummaryDocumentTest, NotApplicableGroupsRoundTrip) {
  SummaryDocument s;
  s.sweep = "compare";
  s.total = 2;
  s.ok = 2;
  EXPECT_FALSE(s.ToJson().contains("not_applicable"));
  EXPECT_FALSE(s.ToJson().at("counts").contains("not_applicable"));
  s.not_applicable.push_back({{"arm3", "mm", "drift", "0"}, "no contexts", {1, 2}});
  const json j = s.ToJson();
  EXPECT_EQ(j.at("counts").at("not_applicable"), 2);
  EXPECT_EQ(j.at("counts").at("failed"), 0);
  EXPECT_EQ(j.at("not_applicable")[0].at("reason"), "no contexts");
  const SummaryDocument back = SummaryDocument::FromJson(j, "s.json");
  ASSERT_EQ(back.not_applicable.size(), 1u);
  EXPECT_EQ(back.not_applicable[0].labels, (CellLabels{"arm3", "mm", "drift", "0"}));
  EXPECT_EQ(back.not_applicable[0].seeds, (std::vector<std::uint64_t>{1, 2}));
  EXPECT_EQ(back.ToJson(), j);
  json bad = j;
  bad["not_applicable"][0].erase("reason");
  EXPECT_EQ(ErrorOf([&] { SummaryDocument::FromJson(bad, "s.json"); }),
            "s.json: /not_applicable/0/reason: missing (required): invalid summary");
}

TEST(SweepIndexTest, NotApplicableCellsAreNeverListedCells) {
  SweepIndex s;
  s.grid = json::array({{{"id", "00000000000000aa"}}, {{"id", "00000000000000bb"}}});
  s.cells = {"00000000000000aa"};
  s.not_applicable = json::array({{{"id", "00000000000000bb"},
                                   {"seed", 1},
                                   {"robot", "arm3"},
                                   {"method", "mm"},
                                   {"load", "drift"},
                                   {"noise", "0"},
                                   {"reason", "no contexts"}}});
  json j = s.ToJson();
  EXPECT_EQ(SweepIndex::FromJson(j, "i.json").ToJson(), j);
  j["not_applicable"][0]["id"] = "00000000000000aa";
  EXPECT_EQ(ErrorOf([&] { SweepIndex::FromJson(j, "i.json"); }),
            "i.json: /not_applicable/0/id: is also a listed cell: a cell not applicable is never "
            "run");
  j["not_applicable"][0].erase("reason");
  EXPECT_EQ(ErrorOf([&] { SweepIndex::FromJson(j, "i.json"); }),
            "i.json: /not_applicable/0/reason: missing or not a string");
  s.not_applicable = json::array();
  EXPECT_FALSE(s.ToJson().contains("not_applicable"));
}

}  // namespace
}  // namespace adb::results
