// Tests for harness/episode_config.cc.

#include "harness/episode_config.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <utility>

#include "common/config_error.h"
#include "fixture.h"

namespace adb::harness {
namespace {

using nlohmann::json;

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a ConfigError";
  return "";
}

TEST(EpisodeConfigTest, RobotDefaultsDeriveFromTheModel) {
  const json r = ResolveRobotEntry("arm3", "s.json", "robots[0]", test::AssetsDir());
  EXPECT_EQ(r["name"], "arm3");
  EXPECT_EQ(r["nq"], 3);
  EXPECT_EQ(r["trajectory"], "joint_sines");
  ASSERT_EQ(r["kp"].size(), 3u);
  // the proximal joint carries more of the arm, so it gets the stiffer gain
  EXPECT_GT(r["kp"][0].get<double>(), r["kp"][2].get<double>());
  const json w = ResolveRobotEntry("iiwa14", "s.json", "robots[1]", test::AssetsDir());
  EXPECT_EQ(w["trajectory"], "figure_eight");
  EXPECT_DOUBLE_EQ(w["period"].get<double>(), 8.0);
}

// a path typed on the command line (no file) may point anywhere; one in a sweep file must stay
// in the tree it is run in (relative, no '..')
TEST(EpisodeConfigTest, AnyUrdfPathRunsFromTheCommandLine) {
  const std::string urdf = test::AssetsDir() + "/robots/arm3.urdf";
  const json r =
      ResolveRobotEntry(json{{"urdf", urdf}, {"period", 2.0}}, "", "--robot", test::AssetsDir());
  EXPECT_EQ(r["name"], "arm3");
  EXPECT_DOUBLE_EQ(r["period"].get<double>(), 2.0);
  EXPECT_NE(ErrorOf([&] {
              ResolveRobotEntry(json{{"urdf", urdf}}, "s.json", "robots[0]", test::AssetsDir());
            }).find("s.json: robots[0].urdf: '" + urdf + "': an absolute path is not allowed"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              ResolveRobotEntry("../robots/arm3.urdf", "s.json", "robots[1]", test::AssetsDir());
            }).find("s.json: robots[1]: '../robots/arm3.urdf': '..' is not allowed"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              ResolvePayloadEntry("/etc/passwd", "s.json", "loads[0].payload", test::AssetsDir(),
                                  {r});
            }).find("s.json: loads[0].payload: '/etc/passwd': an absolute path is not allowed"),
            std::string::npos);
}

TEST(EpisodeConfigTest, BadRobotEntriesNameTheField) {
  const std::string a = test::AssetsDir();
  EXPECT_NE(ErrorOf([&] {
              ResolveRobotEntry("nope", "s.json", "robots[1]", a);
            }).find("s.json: robots[1]"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              ResolveRobotEntry(json{{"name", "arm3"}, {"gains", 1}}, "s.json", "robots[0]", a);
            }).find("robots[0].gains: unknown key"),
            std::string::npos);
  EXPECT_NE(
      ErrorOf([&] {
        ResolveRobotEntry(json{{"name", "arm3"}, {"q0", {0, 0, 9}}}, "s.json", "robots[0]", a);
      }).find("robots[0].q0[2]: outside the joint limits"),
      std::string::npos);
  EXPECT_NE(
      ErrorOf([&] {
        ResolveRobotEntry(json{{"name", "arm3"}, {"kp", {1, -1, 1}}}, "s.json", "robots[0]", a);
      }).find("robots[0].kp[1]: must be > 0"),
      std::string::npos);
}

TEST(EpisodeConfigTest, LoadsResolveAndAreCheckedAgainstEveryRobot) {
  const std::string a = test::AssetsDir();
  const std::vector<json> robots = {ResolveRobotEntry("arm3", "", "", a),
                                    ResolveRobotEntry("iiwa14", "", "", a)};
  const json sw = ResolveLoadEntry("switch_3", "s.json", "loads[0]", a, robots);
  EXPECT_EQ(sw["type"], "random_switch");
  EXPECT_EQ(sw["payloads"].size(), 3u);
  EXPECT_TRUE(sw["payloads"][0].is_null());
  EXPECT_NE(ErrorOf([&] {
              ResolveLoadEntry(
                  json{{"type", "static"}, {"payload", {{"mass", 1}, {"link", "gripper"}}}},
                  "s.json", "loads[2]", a, robots);
            }).find("unknown link 'gripper'"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              ResolveLoadEntry(json{{"type", "random_switch"},
                                    {"payloads", {"none", "point_1kg"}},
                                    {"switch_probability", 2}},
                               "s.json", "loads[0]", a, robots);
            }).find("loads[0].switch_probability: must be in (0, 1)"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              ResolveLoadEntry(json{{"type", "random_switch"},
                                    {"payloads", {"none", "point_1kg"}},
                                    {"switch_probability", 0.1},
                                    {"switch_interval", -0.01}},
                               "s.json", "loads[0]", a, robots);
            }).find("s.json: loads[0].switch_interval: must be"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              ResolveLoadEntry("no_such_schedule", "s.json", "loads[3]", a, robots);
            }).find("s.json: loads[3]: unknown load schedule"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              ResolveLoadEntry(json{{"type", "static"}, {"payload", {{"mass", -2}}}}, "s.json",
                               "loads[0]", a, robots);
            }).find("loads[0].payload.mass: must be >= 0"),
            std::string::npos);
}

// random loads: the declared ranges are checked strictly, naming the file and the JSON path
TEST(EpisodeConfigTest, RandomLoadsAreValidatedWithTheirPath) {
  const std::string a = test::AssetsDir();
  const std::vector<json> robots = {ResolveRobotEntry("arm3", "", "", a),
                                    ResolveRobotEntry("iiwa14", "", "", a)};
  const json ok = ResolveLoadEntry(
      json{{"type", "random_static"}, {"name", "r"}, {"mass", {1, 2}}, {"link", "hand"}}, "s.json",
      "loads[0]", a, {robots[0]});
  EXPECT_EQ(ok, json::parse(R"({"type": "random_static", "name": "r", "link": "hand",
      "mass": [1.0, 2.0], "com_axis": "z", "com": [0.0, 0.0], "shape": {"point": true}})"));
  const json rs = {{"type", "random_static"}, {"mass", {0.5, 2.0}}};
  const json rc = {
      {"type", "random_switch_continuous"}, {"mass", {0.5, 2.0}}, {"switch_interval", 1.0}};
  const auto with = [](json j, const json& extra) {
    j.update(extra);
    return j;
  };
  const std::vector<std::pair<json, std::string>> cases = {
      {with(rs, {{"mass", {2.0, 1.0}}}), "s.json: loads[1].mass: must be ordered"},
      {with(rs, {{"mass", {-1.0, 1.0}}}), "s.json: loads[1].mass[0]: must be >= 0"},
      {with(rs, {{"mass", {0.0, "a"}}}), "s.json: loads[1].mass[1]: must be a number"},
      {with(rs, {{"mass", {1.0}}}), "s.json: loads[1].mass: must be a range [lo, hi]"},
      {with(rs, {{"mass", nullptr}}), "s.json: loads[1].mass: must be a range"},
      {json{{"type", "random_static"}}, "s.json: loads[1].mass: missing"},
      {with(rs, {{"com", {0.1, -0.1}}}), "s.json: loads[1].com: must be ordered"},
      {with(rs, {{"com_axis", "w"}}), "s.json: loads[1].com_axis: must be \"x\", \"y\" or \"z\""},
      {with(rs, {{"link", 5}}), "s.json: loads[1].link: robot 'arm3' has no link 5"},
      {with(rs, {{"link", -2}}), "s.json: loads[1].link: robot 'arm3' has no link -2"},
      {with(rs, {{"link", "hand"}}), "s.json: loads[1].link: robot 'iiwa14' has no link \"hand\""},
      {with(rs, {{"link", 1.5}}), "s.json: loads[1].link: must be a link index"},
      {with(rs, {{"shape", {{"box", {0.1, 0.0, 0.1}}}}}),
       "s.json: loads[1].shape.box: dimensions must be > 0"},
      {with(rs, {{"shape", {{"cone", 1}}}}), "s.json: loads[1].shape.cone: unknown shape"},
      {with(rs, {{"shape", "cube"}}), "s.json: loads[1].shape: must be a shape object"},
      {with(rs, {{"switch_interval", 1.0}}), "s.json: loads[1].switch_interval: unknown key"},
      {with(rc, {{"colour", 1}}), "s.json: loads[1].colour: unknown key"},
      {with(rc, {{"switch_probability", 0.0}}),
       "s.json: loads[1].switch_probability: must be in (0, 1]"},
      {with(rc, {{"switch_interval", -1.0}}), "s.json: loads[1].switch_interval: must be > 0"},
      {with(rc, {{"switch_interval", nullptr}}),
       "s.json: loads[1].switch_interval: missing: with switch_probability 1"},
      {with(rc, {{"min_dwell", -1.0}}), "s.json: loads[1].min_dwell: must be >= 0"},
      {with(rc, {{"mass", {3.0, 1.0}}}), "s.json: loads[1].mass: must be ordered"},
  };
  for (const auto& [entry, message] : cases) {
    EXPECT_NE(
        ErrorOf([&] { ResolveLoadEntry(entry, "s.json", "loads[1]", a, robots); }).find(message),
        std::string::npos)
        << entry.dump() << " should fail with " << message;
  }
  // per-step draws are fine when the probability is below 1
  const json per_step =
      ResolveLoadEntry(with(rc, {{"switch_interval", nullptr}, {"switch_probability", 0.001}}),
                       "s.json", "loads[1]", a, robots);
  EXPECT_TRUE(per_step["switch_interval"].is_null());
  // the shipped random schedules resolve on both robots; an error inside a file names it
  for (const char* name : {"random_tool_load", "random_tool_switching"}) {
    const json c = ResolveLoadEntry(name, "s.json", "loads[0]", a, robots);
    EXPECT_EQ(c["name"], name);
    EXPECT_EQ(c["link"], -1);
  }
  const std::filesystem::path bad =
      std::filesystem::path(::testing::TempDir()) / "bad_random_load.json";
  {
    std::ofstream f(bad);
    f << R"({"type": "random_static", "mass": [0, 1], "com": [1, 0]})";
  }
  EXPECT_NE(ErrorOf([&] {
              ResolveLoadEntry(bad.string(), "", "--load", a, robots);
            }).find(bad.string() + ": load.com: must be ordered"),
            std::string::npos);
}

TEST(EpisodeConfigTest, NoiseAndEpisodeSettings) {
  const json n = ResolveNoiseEntry(0.002, "", "noise[0]");
  EXPECT_DOUBLE_EQ(n["q"].get<double>(), 0.002);
  EXPECT_EQ(n["name"], "0.002");
  EXPECT_NE(ErrorOf([] {
              ResolveNoiseEntry(-0.1, "s.json", "noise[1]");
            }).find("s.json: noise[1]: noise level must be >= 0"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] {
              ResolveNoiseEntry(json{{"q", 0.1}, {"colour", 1}}, "s.json", "noise[0]");
            }).find("noise[0].colour"),
            std::string::npos);
  const json e = ResolveEpisodeSettings(nullptr, "", "episode");
  EXPECT_EQ(e["iterations"], 20);
  EXPECT_NE(ErrorOf([] {
              ResolveEpisodeSettings(json{{"iterations", 0}}, "s.json", "episode");
            }).find("episode.iterations"),
            std::string::npos);
  EXPECT_NE(
      ErrorOf([] {
        ResolveEpisodeSettings(json{{"iterations", 2}, {"pd_iterations", 3}}, "s.json", "episode");
      }).find("pd_iterations"),
      std::string::npos);
}

// episode.variation: on by default, "off" / false / zeros all mean off (one canonical form),
// absent keys take their defaults, and bad values are ConfigErrors naming file and JSON path
TEST(EpisodeConfigTest, VariationDefaultsOffAndCanonicalForm) {
  const json def = ResolveEpisodeSettings(nullptr, "", "episode")["variation"];
  EXPECT_EQ(def,
            (json{{"initial_q", 0.01}, {"initial_qd", 0.01}, {"phase", 0.1}, {"amplitude", 0.03}}));
  EXPECT_EQ(ResolveEpisodeSettings(json::object(), "", "episode")["variation"], def);
  EXPECT_EQ(ResolveEpisodeSettings(json{{"variation", true}}, "", "episode")["variation"], def);
  const json zeros = {{"initial_q", 0.0}, {"initial_qd", 0.0}, {"phase", 0.0}, {"amplitude", 0.0}};
  for (const json& off : {json("off"), json(false), zeros}) {
    EXPECT_EQ(ResolveEpisodeSettings(json{{"variation", off}}, "", "episode")["variation"], zeros)
        << off.dump();
  }
  const json some = ResolveEpisodeSettings(json{{"variation", {{"phase", 0.05}}}}, "", "episode");
  EXPECT_DOUBLE_EQ(some["variation"]["phase"].get<double>(), 0.05);
  EXPECT_DOUBLE_EQ(some["variation"]["amplitude"].get<double>(), 0.03);
  // the canonical form reads back to itself
  EXPECT_EQ(ResolveEpisodeSettings(some, "", "episode"), some);
}

TEST(EpisodeConfigTest, BadVariationValuesNameTheirPath) {
  const std::pair<json, std::string> bad[] = {
      {json("on"), "s.json: episode.variation: must be an object"},
      {json(0.01), "s.json: episode.variation: must be an object"},
      {json{{"initial_q", 0.01}, {"phase_shift", 0.1}}, "episode.variation.phase_shift"},
      {json{{"initial_q", -0.01}}, "s.json: episode.variation.initial_q"},
      {json{{"initial_qd", std::nan("")}}, "s.json: episode.variation.initial_qd"},
      {json{{"phase", "0.1"}}, "s.json: episode.variation.phase"},
      {json{{"phase", 4.0}}, "s.json: episode.variation.phase: must be in [0, 3.14159]"},
      {json{{"amplitude", 0.6}}, "s.json: episode.variation.amplitude: must be in [0, 0.5]"},
      {json{{"amplitude", -0.03}}, "s.json: episode.variation.amplitude"},
      {json{{"initial_q", 0.2}}, "s.json: episode.variation.initial_q: must be in [0, 0.1]"},
  };
  for (const auto& [v, message] : bad) {
    const std::string e = ErrorOf([&] {
      ResolveEpisodeSettings(json{{"variation", v}}, "s.json", "episode");
    });
    EXPECT_NE(e.find(message), std::string::npos) << v.dump() << " -> " << e;
  }
}

}  // namespace
}  // namespace adb::harness
