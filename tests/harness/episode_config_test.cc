// Tests for harness/episode_config.cc.

#include "harness/episode_config.h"

#include <gtest/gtest.h>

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

TEST(EpisodeConfigTest, AnyUrdfPathRuns) {
  const json r = ResolveRobotEntry(json{{"urdf", test::AssetsDir() + "/robots/arm3.urdf"}, {"period", 2.0}}, "s.json",
                                   "robots[0]", test::AssetsDir());
  EXPECT_EQ(r["name"], "arm3");
  EXPECT_DOUBLE_EQ(r["period"].get<double>(), 2.0);
}

TEST(EpisodeConfigTest, BadRobotEntriesNameTheField) {
  const std::string a = test::AssetsDir();
  EXPECT_NE(ErrorOf([&] { ResolveRobotEntry("nope", "s.json", "robots[1]", a); }).find("s.json: robots[1]"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { ResolveRobotEntry(json{{"name", "arm3"}, {"gains", 1}}, "s.json", "robots[0]", a); })
                .find("robots[0].gains: unknown key"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { ResolveRobotEntry(json{{"name", "arm3"}, {"q0", {0, 0, 9}}}, "s.json", "robots[0]", a); })
                .find("robots[0].q0[2]: outside the joint limits"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { ResolveRobotEntry(json{{"name", "arm3"}, {"kp", {1, -1, 1}}}, "s.json", "robots[0]", a); })
                .find("robots[0].kp[1]: must be > 0"), std::string::npos);
}

TEST(EpisodeConfigTest, LoadsResolveAndAreCheckedAgainstEveryRobot) {
  const std::string a = test::AssetsDir();
  const std::vector<json> robots = {ResolveRobotEntry("arm3", "", "", a), ResolveRobotEntry("iiwa14", "", "", a)};
  const json sw = ResolveLoadEntry("switch_3", "s.json", "loads[0]", a, robots);
  EXPECT_EQ(sw["type"], "random_switch");
  EXPECT_EQ(sw["payloads"].size(), 3u);
  EXPECT_TRUE(sw["payloads"][0].is_null());
  EXPECT_NE(ErrorOf([&] {
              ResolveLoadEntry(json{{"type", "static"}, {"payload", {{"mass", 1}, {"link", "gripper"}}}}, "s.json",
                               "loads[2]", a, robots);
            }).find("unknown link 'gripper'"), std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              ResolveLoadEntry(json{{"type", "random_switch"}, {"payloads", {"none", "point_1kg"}}, {"switch_probability", 2}},
                               "s.json", "loads[0]", a, robots);
            }).find("loads[0].switch_probability: must be in (0, 1)"), std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              ResolveLoadEntry(json{{"type", "random_switch"}, {"payloads", {"none", "point_1kg"}},
                                    {"switch_probability", 0.1}, {"switch_interval", -0.01}},
                               "s.json", "loads[0]", a, robots);
            }).find("s.json: loads[0].switch_interval: must be"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { ResolveLoadEntry("no_such_schedule", "s.json", "loads[3]", a, robots); })
                .find("s.json: loads[3]: unknown load schedule"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { ResolveLoadEntry(json{{"type", "static"}, {"payload", {{"mass", -2}}}}, "s.json", "loads[0]", a, robots); })
                .find("loads[0].payload.mass: must be >= 0"), std::string::npos);
}

TEST(EpisodeConfigTest, NoiseAndEpisodeSettings) {
  const json n = ResolveNoiseEntry(0.002, "", "noise[0]");
  EXPECT_DOUBLE_EQ(n["q"].get<double>(), 0.002);
  EXPECT_EQ(n["name"], "0.002");
  EXPECT_NE(ErrorOf([] { ResolveNoiseEntry(-0.1, "s.json", "noise[1]"); }).find("s.json: noise[1]: noise level must be >= 0"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { ResolveNoiseEntry(json{{"q", 0.1}, {"colour", 1}}, "s.json", "noise[0]"); }).find("noise[0].colour"),
            std::string::npos);
  const json e = ResolveEpisodeSettings(nullptr, "", "episode");
  EXPECT_EQ(e["iterations"], 20);
  EXPECT_NE(ErrorOf([] { ResolveEpisodeSettings(json{{"iterations", 0}}, "s.json", "episode"); }).find("episode.iterations"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { ResolveEpisodeSettings(json{{"iterations", 2}, {"pd_iterations", 3}}, "s.json", "episode"); })
                .find("pd_iterations"), std::string::npos);
}

}  // namespace
}  // namespace adb::harness
