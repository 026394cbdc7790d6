// Tests for harness/sweep_config.cc.

#include "harness/sweep_config.h"

#include <gtest/gtest.h>

#include <regex>
#include <set>

#include "common/config_error.h"
#include "harness/snapshots.h"
#include "sweep_fakes.h"

namespace adb::harness {
namespace {

using nlohmann::json;
using test::FakeRegistry;
using test::FakeResolvers;
using test::SmallSweepDoc;

Sweep Parse(const json& doc) {
  return ParseSweep(doc, "sweep.json", FakeRegistry(), FakeResolvers(), "/assets");
}

// the message of the ConfigError that parsing `doc` throws
std::string ErrorOf(const json& doc) {
  try {
    Parse(doc);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "<no error>";
}

TEST(Fnv1aTest, KnownVectors) {
  // the published FNV-1a 64 test vectors
  EXPECT_EQ(Fnv1a64(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(Fnv1a64("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(Fnv1a64("foobar"), 0x85944171f73967e8ULL);
}

TEST(ConfigIdTest, HashOfTheSortedCompactDump) {
  // keys written out of order hash like the sorted compact text
  const json j = json::parse(R"({"b": 1, "a": [1, 2.5, "x"]})");
  char expected[17];
  std::snprintf(expected, sizeof expected, "%016llx",
                static_cast<unsigned long long>(Fnv1a64(R"({"a":[1,2.5,"x"],"b":1})")));
  EXPECT_EQ(ConfigId(j), expected);
  EXPECT_TRUE(std::regex_match(ConfigId(j), std::regex("[0-9a-f]{16}")));
  EXPECT_NE(ConfigId(j), ConfigId(json::parse(R"({"b": 2, "a": [1, 2.5, "x"]})")));
}

TEST(SweepConfigTest, ExpandsTheGridRobotMajorSeedFastest) {
  const Sweep s = Parse(SmallSweepDoc());
  ASSERT_EQ(s.cells.size(), 2u * 2 * 2 * 2 * 3);
  EXPECT_EQ(s.name, "small");
  EXPECT_EQ(s.description, "fake sweep");
  for (std::size_t i = 0; i < s.cells.size(); ++i) EXPECT_EQ(s.cells[i].index, static_cast<int>(i));
  const auto label = [](const SweepCell& c) {
    return c.labels.robot + "|" + c.labels.method + "|" + c.labels.load + "|" + c.labels.noise +
           "|" + std::to_string(c.seed);
  };
  EXPECT_EQ(label(s.cells[0]), "arm3|pd|static_1kg|0|1");
  EXPECT_EQ(label(s.cells[1]), "arm3|pd|static_1kg|0|2");
  EXPECT_EQ(label(s.cells[3]), "arm3|pd|static_1kg|0.01|1");
  EXPECT_EQ(label(s.cells[6]), "arm3|pd|switch_2|0|1");
  EXPECT_EQ(label(s.cells[12]), "arm3|lwpr[w_gen=0.1]|static_1kg|0|1");
  EXPECT_EQ(label(s.cells[24]), "iiwa14|pd|static_1kg|0|1");
  EXPECT_EQ(label(s.cells[47]), "iiwa14|lwpr[w_gen=0.1]|switch_2|0.01|3");

  // the canonical configuration of one cell
  const json& c = s.cells[12].spec.config;
  EXPECT_EQ(c.at("robot"), json::parse(R"({"name": "arm3", "urdf": "/assets/robots/arm3.urdf"})"));
  EXPECT_EQ(c.at("method"), json::parse(R"({"name": "lwpr", "label": "lwpr[w_gen=0.1]",
                                           "params": {"w_gen": 0.1, "init_D": 25.0}})"));
  EXPECT_EQ(c.at("load"), json::parse(R"({"name": "static_1kg", "type": "static"})"));
  EXPECT_EQ(c.at("noise").at("q"), 0);
  EXPECT_EQ(c.at("seed"), 1);
  EXPECT_EQ(c.at("episode"), json::parse(R"({"duration": 2.0})"));
  EXPECT_EQ(c.size(), 6u);
  EXPECT_EQ(s.cells[12].spec.id, ConfigId(c));

  // the resolved sweep lists the canonical axes
  EXPECT_EQ(s.resolved.at("methods").size(), 2u);
  EXPECT_EQ(s.resolved.at("seeds"), json::parse("[1, 2, 3]"));
  EXPECT_EQ(s.id, ConfigId(s.resolved));
}

// a method entry may name itself: results carry the given label instead of name[params]
TEST(SweepConfigTest, AGivenMethodLabelNamesItsCells) {
  json doc = SmallSweepDoc();
  doc["methods"] = json::parse(R"(["pd", {"name": "lwpr", "params": {"w_gen": 0.1},
                                          "label": "lwpr wide"}])");
  const Sweep s = Parse(doc);
  EXPECT_EQ(s.cells[0].labels.method, "pd");
  EXPECT_EQ(s.cells[12].labels.method, "lwpr wide");
  EXPECT_EQ(s.cells[12].spec.config.at("method").at("label"), "lwpr wide");
}

TEST(SweepConfigTest, IdsAreStableUniqueAndIndependentOfKeyOrder) {
  const Sweep a = Parse(SmallSweepDoc());
  const Sweep b = Parse(SmallSweepDoc());
  std::set<std::string> ids;
  for (std::size_t i = 0; i < a.cells.size(); ++i) {
    EXPECT_EQ(a.cells[i].spec.id, b.cells[i].spec.id);
    EXPECT_EQ(a.cells[i].spec.config.dump(), b.cells[i].spec.config.dump());
    ids.insert(a.cells[i].spec.id);
  }
  EXPECT_EQ(ids.size(), a.cells.size());

  // the same sweep written with other key orders and equivalent spellings
  const json reordered = json::parse(R"({
    "episode": {"duration": 2.0}, "seeds": [1, 2, 3], "noise": [0, 0.01],
    "loads": ["static_1kg", "switch_2"],
    "methods": [{"name": "pd"}, {"params": {"w_gen": 0.1}, "name": "lwpr"}],
    "robots": ["arm3", "iiwa14"], "description": "fake sweep", "name": "small"})");
  const Sweep c = Parse(reordered);
  ASSERT_EQ(c.cells.size(), a.cells.size());
  for (std::size_t i = 0; i < a.cells.size(); ++i)
    EXPECT_EQ(c.cells[i].spec.id, a.cells[i].spec.id);

  // any change of the configuration changes the ids
  json other = SmallSweepDoc();
  other["episode"]["duration"] = 3.0;
  const Sweep d = Parse(other);
  for (std::size_t i = 0; i < a.cells.size(); ++i)
    EXPECT_NE(d.cells[i].spec.id, a.cells[i].spec.id);
  // cells that differ only in the seed differ in id
  EXPECT_NE(a.cells[0].spec.id, a.cells[1].spec.id);
}

TEST(SweepConfigTest, SeedRangeAndDefaults) {
  json doc = SmallSweepDoc();
  doc["seeds"] = json::parse(R"({"first": 5, "count": 3})");
  doc.erase("name");
  doc.erase("description");
  doc.erase("episode");
  const Sweep s = Parse(doc);
  EXPECT_EQ(s.resolved.at("seeds"), json::parse("[5, 6, 7]"));
  EXPECT_EQ(s.name, "sweep");  // the file's stem
  EXPECT_EQ(s.cells[0].spec.config.at("episode"), json::parse(R"({"duration": 1.0})"));
}

TEST(SweepConfigTest, SnapshotsAreValidatedAndOutsideTheCells) {
  json doc = SmallSweepDoc();
  const Sweep without = Parse(doc);
  doc["snapshots"] = json::parse(R"({"methods": ["lwpr"], "robots": ["arm3"], "seeds": [2],
      "at": ["start", "end"], "width": 320, "height": 200, "supersample": 2, "max_switches": 3,
      "cameras": {"iiwa14": {"eye": [3, -3, 2], "fov": 35}}})");
  const Sweep with = Parse(doc);
  EXPECT_EQ(with.snapshots, doc["snapshots"]);
  EXPECT_EQ(with.resolved.at("snapshots"), doc["snapshots"]);
  EXPECT_TRUE(without.snapshots.is_null());
  for (std::size_t i = 0; i < with.cells.size(); ++i) {
    EXPECT_EQ(with.cells[i].spec.id, without.cells[i].spec.id);
  }
  const SnapshotSettings s =
      ParseSnapshotSettings(with.snapshots, "sweep.json", "snapshots", with.cells);
  EXPECT_EQ(s.width, 320);
  EXPECT_EQ(s.height, 200);
  EXPECT_EQ(s.supersample, 2);
  EXPECT_EQ(s.max_switches, 3);
  EXPECT_TRUE(s.Takes("start"));
  EXPECT_FALSE(s.Takes("switch"));
  ASSERT_NE(s.CameraFor("iiwa14"), nullptr);
  EXPECT_EQ(*s.CameraFor("iiwa14")->fov_deg, 35.0);
  EXPECT_FALSE(s.CameraFor("iiwa14")->target.has_value());
  EXPECT_EQ(s.CameraFor("arm3"), nullptr);
  // the method by name selects it under any label; every other filter must match too
  int selected = 0;
  for (const SweepCell& c : with.cells) {
    const bool expect =
        c.labels.robot == "arm3" && c.seed == 2 && c.spec.config.at("method").at("name") == "lwpr";
    EXPECT_EQ(SnapshotSelects(s, c), expect) << c.spec.id;
    selected += expect ? 1 : 0;
  }
  EXPECT_EQ(selected, 2 * 2);  // loads x noise
  // no filter: every cell; the defaults
  const SnapshotSettings all =
      ParseSnapshotSettings(json::object(), "sweep.json", "snapshots", with.cells);
  for (const SweepCell& c : with.cells) EXPECT_TRUE(SnapshotSelects(all, c));
  EXPECT_EQ(all.at, (std::vector<std::string>{"start", "end_of_learning", "switch", "end"}));
  EXPECT_EQ(all.width, 640);
}

TEST(SweepConfigTest, BadSnapshotsNameFileAndPath) {
  const std::pair<const char*, const char*> cases[] = {
      {R"({"snapshots": [1]})", "sweep.json: snapshots: must be an object, got array"},
      {R"({"snapshots": {"method": ["pd"]}})", "sweep.json: snapshots.method: unknown key"},
      {R"({"snapshots": {"methods": ["mm"]}})",
       "sweep.json: snapshots.methods[0]: 'mm' is not one of the sweep's methods"},
      {R"({"snapshots": {"methods": "pd"}})",
       "sweep.json: snapshots.methods: must be a non-empty array"},
      {R"({"snapshots": {"at": ["start", "middle"]}})",
       "sweep.json: snapshots.at[1]: 'middle' is not one of the sweep's moments: end, "
       "end_of_learning, start, switch"},
      {R"({"snapshots": {"at": ["end", "end"]}})",
       "sweep.json: snapshots.at[1]: 'end' is listed twice"},
      {R"({"snapshots": {"seeds": [9]}})",
       "sweep.json: snapshots.seeds[0]: 9 is not a seed of the sweep"},
      {R"({"snapshots": {"seeds": [-1]}})",
       "sweep.json: snapshots.seeds[0]: must be a non-negative integer"},
      {R"({"snapshots": {"width": 8}})", "sweep.json: snapshots.width: "},
      {R"({"snapshots": {"height": 5000}})",
       "sweep.json: snapshots.height: must be at most 4096, got 5000"},
      {R"({"snapshots": {"supersample": 1.5}})", "sweep.json: snapshots.supersample: "},
      {R"({"snapshots": {"cells": ["0123456789abcdef"]}})",
       "sweep.json: snapshots.cells[0]: '0123456789abcdef' is not one of the sweep's cell ids"},
      {R"({"snapshots": {"cameras": {"ur5": {}}}})",
       "sweep.json: snapshots.cameras.ur5: 'ur5' is not one of the sweep's robots: arm3, iiwa14"},
      {R"({"snapshots": {"cameras": {"arm3": {"eye": [1, 2]}}}})",
       "sweep.json: snapshots.cameras.arm3.eye: must be an array [x, y, z] of 3 numbers"},
      {R"({"snapshots": {"cameras": {"arm3": {"fov": 200}}}})",
       "sweep.json: snapshots.cameras.arm3.fov: must be below 170 degrees"},
      {R"({"snapshots": {"cameras": {"arm3": {"eye": [1, 1, 1], "target": [1, 1, 1]}}}})",
       "sweep.json: snapshots.cameras.arm3: eye and target must differ"},
      {R"({"snapshots": {"cameras": {"arm3": {"up": [0, 0, 1]}}}})",
       "sweep.json: snapshots.cameras.arm3.up: unknown key"},
  };
  for (const auto& [patch, message] : cases) {
    json doc = SmallSweepDoc();
    doc.merge_patch(json::parse(patch));
    const std::string error = ErrorOf(doc);
    EXPECT_EQ(error.rfind(message, 0), 0u) << patch << "\n  got: " << error;
  }
}

struct BadCase {
  const char* what;
  const char* patch;  // JSON merge patch on SmallSweepDoc()
  const char* message;
};

TEST(SweepConfigTest, BadSweepsNameFileAndPath) {
  const BadCase cases[] = {
      {"unknown top-level key", R"({"robot": ["arm3"]})",
       "sweep.json: robot: unknown key; allowed: description, episode, loads, methods, name, "
       "noise, robots, seeds, snapshots"},
      {"unknown method", R"({"methods": ["pd", "lwpr2"]})",
       "sweep.json: methods[1]: unknown method 'lwpr2'; known methods: pd, lwpr, unstable, broken"},
      {"unknown method object", R"({"methods": ["pd", {"name": "mm"}]})",
       "sweep.json: methods[1].name: unknown method 'mm'; known methods: pd, lwpr, unstable, "
       "broken"},
      {"bad method param",
       R"({"methods": ["pd", "lwpr", {"name": "lwpr", "params": {"w_gen": 1.5}}]})",
       "sweep.json: methods[2].params.w_gen: must be in (0, 1), got 1.5"},
      {"unknown method param", R"({"methods": [{"name": "lwpr", "params": {"wgen": 0.5}}]})",
       "sweep.json: methods[0].params.wgen: unknown parameter of method 'lwpr' (allowed: w_gen, "
       "init_D)"},
      {"unknown method entry key", R"({"methods": [{"name": "lwpr", "parms": {}}]})",
       "sweep.json: methods[0].parms: unknown key; allowed: name, params, label"},
      {"empty method label", R"({"methods": [{"name": "lwpr", "label": ""}]})",
       "sweep.json: methods[0].label: must be a non-empty string (the method's name in results), "
       "got \"\""},
      {"method label not a string", R"({"methods": [{"name": "lwpr", "label": 3}]})",
       "sweep.json: methods[0].label: must be a non-empty string (the method's name in results), "
       "got 3"},
      {"two methods one label",
       R"({"methods": [{"name": "lwpr", "label": "x"}, {"name": "pd", "label": "x"}]})",
       "sweep.json: methods[1]: its label 'x' is also that of methods[0]; results could not tell "
       "them apart (give one another name)"},
      {"method params not an object", R"({"methods": [{"name": "lwpr", "params": [1]}]})",
       "sweep.json: methods[0].params: must be an object, got array"},
      {"method entry a number", R"({"methods": [3]})",
       "sweep.json: methods[0]: must be a method name or {\"name\", \"params\"}, got number"},
      {"duplicate method", R"({"methods": ["pd", {"name": "pd", "params": {}}]})",
       "sweep.json: methods[1]: duplicates methods[0]"},
      {"negative noise", R"({"noise": [0, -0.01]})",
       "sweep.json: noise[1]: must be >= 0, got -0.01"},
      {"negative noise field", R"({"noise": [{"name": "x", "q": 0.1, "qd": -1}]})",
       "sweep.json: noise[0].qd: must be >= 0, got -1"},
      {"empty robots", R"({"robots": []})",
       "sweep.json: robots: must list at least one entry, got []"},
      {"empty methods", R"({"methods": []})",
       "sweep.json: methods: must list at least one entry, got []"},
      {"empty loads", R"({"loads": []})",
       "sweep.json: loads: must list at least one entry, got []"},
      {"empty noise", R"({"noise": []})",
       "sweep.json: noise: must list at least one entry, got []"},
      {"empty seeds", R"({"seeds": []})",
       "sweep.json: seeds: must list at least one entry, got []"},
      {"missing axis", R"({"loads": null})",
       "sweep.json: loads: missing; the sweep must list its loads"},
      {"missing seeds", R"({"seeds": null})",
       "sweep.json: seeds: missing; the sweep must list its seeds"},
      {"axis not an array", R"({"robots": "arm3"})",
       "sweep.json: robots: must be an array, got string"},
      {"fractional seed", R"({"seeds": [1, 2.5]})",
       "sweep.json: seeds[1]: must be a non-negative integer, got 2.5"},
      {"negative seed", R"({"seeds": [1, -2]})",
       "sweep.json: seeds[1]: must be a non-negative integer, got -2"},
      {"string seed", R"({"seeds": ["1"]})",
       "sweep.json: seeds[0]: must be a non-negative integer, got \"1\""},
      {"duplicate seed", R"({"seeds": [1, 2, 1]})",
       "sweep.json: seeds[2]: duplicate seed 1 (also seeds[0])"},
      {"seed range without count", R"({"seeds": {"first": 1}})",
       "sweep.json: seeds.count: missing; a seed range is {\"first\": f, \"count\": n}"},
      {"seed range of zero", R"({"seeds": {"first": 1, "count": 0}})",
       "sweep.json: seeds.count: must be in [1, 1000000], got 0"},
      {"seed range unknown key", R"({"seeds": {"first": 1, "count": 2, "step": 2}})",
       "sweep.json: seeds.step: unknown key; allowed: count, first"},
      {"seeds a string", R"({"seeds": "1-3"})",
       "sweep.json: seeds: must be an array of integers or {\"first\", \"count\"}, got string"},
      {"unknown robot", R"({"robots": ["arm3", "ur5"]})",
       "sweep.json: robots[1]: unknown robot 'ur5'; known robots: arm3, iiwa14"},
      {"duplicate robot", R"({"robots": ["arm3", "iiwa14", "arm3"]})",
       "sweep.json: robots[2]: duplicates robots[0]"},
      {"label clash", R"({"loads": ["a", {"name": "a", "type": "sudden"}]})",
       "sweep.json: loads[1]: its label 'a' is also that of loads[0]; results could not tell them "
       "apart (give one another name)"},
      {"name not a string", R"({"name": 7})", "sweep.json: name: must be a string, got number"},
      {"bad episode key", R"({"episode": {"durration": 1}})",
       "sweep.json: episode.durration: unknown key"},
  };
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.what);
    json doc = SmallSweepDoc();
    doc.merge_patch(json::parse(c.patch));
    EXPECT_EQ(ErrorOf(doc), c.message);
  }
  EXPECT_EQ(ErrorOf(json::parse("[1, 2]")), "sweep.json: a sweep must be a JSON object, got array");
}

// a method on discrete contexts does not apply to a load schedule without them: the cells of the
// continuous schedules (the random-load ones too) are planned as not applicable, with the
// method's reason, and never handed to the cell check
TEST(SweepConfigTest, DiscreteContextMethodsAreNotApplicableToContinuousSchedules) {
  MethodRegistry registry = FakeRegistry();
  MethodInfo mm;
  mm.name = "mm";
  mm.description = "needs contexts";
  mm.make = [](const MethodContext&) -> std::unique_ptr<Method> { return nullptr; };
  mm.applicability = [](const json&, const json& load) {
    return DiscreteContextsApplicability(load);
  };
  registry.Register(mm);
  for (const char* type : {"continuous", "random_static", "random_switch_continuous"}) {
    SCOPED_TRACE(type);
    json doc = SmallSweepDoc();
    doc["methods"] = {"pd", "mm"};
    doc["loads"] = {"static_1kg", {{"name", "r"}, {"type", type}}};
    SweepResolvers resolvers = FakeResolvers();
    int checked = 0;
    resolvers.cell = [&](const json& config, const std::string&) {
      ++checked;
      EXPECT_FALSE(config["method"]["name"] == "mm" && config["load"]["type"] == type);
    };
    const Sweep sweep = ParseSweep(doc, "sweep.json", registry, resolvers, "/assets");
    // robots 2, noise 2, seeds 3: 12 cells per (method, load)
    ASSERT_EQ(sweep.not_applicable.size(), 12u);
    // the grid plans every cell; each configuration that applies is checked once (its seeds
    // change no other field)
    EXPECT_EQ(sweep.cells.size(), 4u * 12);
    EXPECT_EQ(checked, 3 * 4);
    for (const SweepCell& c : sweep.not_applicable) {
      EXPECT_EQ(c.labels.method, "mm");
      EXPECT_EQ(c.labels.load, "r");
      EXPECT_EQ(c.not_applicable,
                std::string("works on discrete contexts; the ") + type + " load schedule has none");
    }
    for (const SweepCell& c : sweep.cells) {
      EXPECT_EQ(c.not_applicable.empty(), !(c.labels.method == "mm" && c.labels.load == "r"));
    }
    // every grid position is either a cell to run or a cell not applicable
    std::set<int> positions;
    for (const SweepCell& c : sweep.cells) positions.insert(c.index);
    for (const SweepCell& c : sweep.not_applicable) positions.insert(c.index);
    EXPECT_EQ(positions.size(), 48u);
    EXPECT_EQ(*positions.rbegin(), 47);
  }
  // the same schedules with methods that apply to every load: all cells run
  json doc = SmallSweepDoc();
  doc["loads"] = {{{"name", "r"}, {"type", "random_static"}}};
  const Sweep sweep = ParseSweep(doc, "sweep.json", registry, FakeResolvers(), "/assets");
  EXPECT_EQ(sweep.cells.size(), 2u * 2 * 1 * 2 * 3);
  EXPECT_TRUE(sweep.not_applicable.empty());
}

TEST(SweepConfigTest, UnsetResolversAreAnError) {
  SweepResolvers partial = FakeResolvers();
  partial.noise = nullptr;
  EXPECT_THROW(ParseSweep(SmallSweepDoc(), "sweep.json", FakeRegistry(), partial, "/assets"),
               std::logic_error);
}

TEST(SweepConfigTest, MissingAndMalformedFiles) {
  const auto registry = FakeRegistry();
  const auto resolvers = FakeResolvers();
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("adb_sweep_config_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  try {
    LoadSweepFile(dir / "nope.json", registry, resolvers, "/assets");
    ADD_FAILURE() << "no error for a missing file";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), (dir / "nope.json").string());
    EXPECT_NE(std::string(e.what()).find("no such file"), std::string::npos) << e.what();
  }
  WriteFileAtomic(dir / "bad.json", "{\"robots\": [\"arm3\"],\n  \"methods\": [pd]}\n");
  try {
    LoadSweepFile(dir / "bad.json", registry, resolvers, "/assets");
    ADD_FAILURE() << "no error for malformed JSON";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), (dir / "bad.json").string());
    EXPECT_NE(std::string(e.what()).find("malformed JSON at line 2"), std::string::npos)
        << e.what();
  }
  // a valid file names its errors by the file
  json doc = SmallSweepDoc();
  doc["noise"] = json::parse("[-1]");
  WriteFileAtomic(dir / "neg.json", doc.dump());
  try {
    LoadSweepFile(dir / "neg.json", registry, resolvers, "/assets");
    ADD_FAILURE() << "no error for negative noise";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              (dir / "neg.json").string() + ": noise[0]: must be >= 0, got -1");
  }
  std::filesystem::remove_all(dir);
}

TEST(ShardTest, ParsesOnlyValidShards) {
  const Shard s = ParseShard("1/3");
  EXPECT_EQ(s.index, 1);
  EXPECT_EQ(s.count, 3);
  EXPECT_EQ(ParseShard("0/1").count, 1);
  for (const char* bad : {"3/3", "-1/3", "a/b", "1", "1/0", "1/3x", "/3", "1/", ""}) {
    SCOPED_TRACE(bad);
    try {
      ParseShard(bad);
      ADD_FAILURE() << "accepted";
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.path(), "--shard");
    }
  }
}

TEST(ShardTest, ShardsPartitionTheGrid) {
  const Sweep s = Parse(SmallSweepDoc());
  std::multiset<std::string> seen;
  for (int i = 0; i < 3; ++i) {
    const std::vector<SweepCell> part = SelectShard(s.cells, {i, 3});
    EXPECT_EQ(part.size(), s.cells.size() / 3);
    for (const SweepCell& c : part) seen.insert(c.spec.id);
    // deterministic
    const std::vector<SweepCell> again = SelectShard(s.cells, {i, 3});
    ASSERT_EQ(again.size(), part.size());
    for (std::size_t k = 0; k < part.size(); ++k) EXPECT_EQ(again[k].spec.id, part[k].spec.id);
  }
  EXPECT_EQ(seen.size(), s.cells.size());
  for (const SweepCell& c : s.cells) EXPECT_EQ(seen.count(c.spec.id), 1u);
  EXPECT_EQ(SelectShard(s.cells, {0, 1}).size(), s.cells.size());
}

}  // namespace
}  // namespace adb::harness

namespace adb::harness {
namespace {

TEST(SweepConfigTest, EveryConfigurationIsCheckedAndABadFieldIsNamedAtItsSweepEntry) {
  SweepResolvers resolvers = FakeResolvers();
  int checked = 0;
  std::set<std::uint64_t> seeds_seen;
  // the check refuses the second robot's cells (as a typed configuration would a bad field)
  resolvers.cell = [&](const json& config, const std::string& file) {
    ++checked;
    seeds_seen.insert(config["seed"].get<std::uint64_t>());
    if (config["robot"]["name"] == "iiwa14") throw ConfigError(file, "robot.kp[1]", "must be >= 0");
  };
  std::string message;
  try {
    ParseSweep(SmallSweepDoc(), "sweep.json", FakeRegistry(), resolvers, "/assets");
  } catch (const ConfigError& e) {
    message = e.what();
  }
  EXPECT_EQ(message, "sweep.json: robots[1].kp[1]: must be >= 0");
  // once per configuration but the seed, with the first seed: the first robot's 2 x 2 x 2
  // configurations, then the first bad one
  EXPECT_EQ(checked, 2 * 2 * 2 + 1);
  EXPECT_EQ(seeds_seen, (std::set<std::uint64_t>{1}));
  // without a check the grid is as before
  EXPECT_EQ(Parse(SmallSweepDoc()).cells.size(), 48u);
}

TEST(SweepConfigTest, TheGridMakesEachCellAndItsIdOnDemand) {
  const Sweep s = Parse(SmallSweepDoc());
  for (std::size_t i = 0; i < s.cells.size(); ++i) {
    const SweepCell full = s.cells[i];
    const SweepCell bare = s.cells.Cell(i, false);
    EXPECT_EQ(full.spec.id, ConfigId(full.spec.config)) << i;
    EXPECT_EQ(s.cells.Id(i), full.spec.id);
    EXPECT_EQ(bare.spec.id, full.spec.id);
    EXPECT_TRUE(bare.spec.config.is_null());
    EXPECT_EQ(bare.labels.method, full.labels.method);
    EXPECT_EQ(bare.method_name, full.spec.config.at("method").at("name"));
    EXPECT_EQ(bare.seed, full.seed);
    EXPECT_EQ(s.cells.CombinationOf(i), i / 3);
  }
  std::size_t n = 0;
  for (const SweepCell& c : s.cells) EXPECT_EQ(c.index, static_cast<int>(n++));
  EXPECT_EQ(n, 48u);
  EXPECT_THROW(s.cells.Cell(48, false), std::exception);
}

TEST(SweepConfigTest, AMillionCellGridHoldsItsAxesAlone) {
  json doc = SmallSweepDoc();
  doc["robots"] = json::array({"arm3"});
  doc["methods"] = json::array({"pd"});
  doc["loads"] = json::array({"static_1kg"});
  doc["noise"] = json::array({0});
  doc["seeds"] = json{{"first", 7u}, {"count", 1000000u}};
  const Sweep s = Parse(doc);
  ASSERT_EQ(s.cells.size(), 1000000u);
  EXPECT_EQ(s.cells.combinations(), 1u);
  const SweepCell last = s.cells[999999];
  EXPECT_EQ(last.seed, 1000006u);
  EXPECT_EQ(last.spec.id, ConfigId(last.spec.config));
  EXPECT_EQ(SelectShard(s.cells, {999998, 1000000}).at(0).seed, 1000005u);
  EXPECT_EQ(ShardSize(s.cells.size(), {3, 7}), 142857u);
  EXPECT_EQ(ShardCellIndex({3, 7}, 2), 17u);
}

}  // namespace
}  // namespace adb::harness
