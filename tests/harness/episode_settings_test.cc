// Tests for harness/episode_settings.cc (the typed episode configuration) and the sensor
// filter's constants in sim/sensors.cc.

#include "harness/episode_settings.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "common/config_error.h"
#include "fixture.h"
#include "harness/episode_config.h"
#include "sim/sensors.h"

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

json Canonical(const std::string& robot = "arm3") {
  const json r = ResolveRobotEntry(robot, "", "robots[0]", test::AssetsDir());
  return {{"robot", r},
          {"method", {{"name", "pd"}, {"params", json::object()}, {"label", "pd"}}},
          {"load", ResolveLoadEntry("switch_3", "", "loads[0]", test::AssetsDir(), {r})},
          {"noise", ResolveNoiseEntry(0.01, "", "noise[0]")},
          {"seed", 7},
          {"episode", ResolveEpisodeSettings(json{{"iterations", 5}, {"adaptation_window", 0.5}},
                                             "", "episode")}};
}

TEST(EpisodeSettingsTest, ReadsEveryConcernFromTheCanonicalConfiguration) {
  const json c = Canonical();
  const EpisodeConfig e = ParseEpisodeConfig(c, "s.json");
  EXPECT_EQ(e.robot.name, "arm3");
  EXPECT_EQ(e.robot.nq, 3);
  EXPECT_EQ(e.robot.trajectory, TrajectoryKind::kJointSines);
  ASSERT_EQ(e.robot.kp.size(), 3);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(e.robot.kp[i], c["robot"]["kp"][i].get<double>());
    EXPECT_EQ(e.robot.kd[i], c["robot"]["kd"][i].get<double>());
    EXPECT_EQ(e.robot.q0[i], c["robot"]["q0"][i].get<double>());
  }
  EXPECT_EQ(e.robot.period, 4.0);
  EXPECT_FALSE(e.robot.figure_eight_center.has_value());
  EXPECT_EQ(e.robot.figure_eight_width, 0.15);
  EXPECT_EQ(e.method.name, "pd");
  EXPECT_EQ(e.method.label, "pd");
  EXPECT_EQ(e.load.type, "random_switch");
  EXPECT_EQ(e.load.canonical, c["load"]);
  EXPECT_EQ(e.noise.sensors.q_std, 0.01);
  EXPECT_EQ(e.noise.sensors.qd_std, 0.01);
  EXPECT_EQ(e.noise.sensors.qdd_cutoff_hz, 20.0);
  EXPECT_EQ(e.seed, 7u);
  EXPECT_EQ(e.episode.iterations, 5);
  EXPECT_EQ(e.episode.pd_iterations, 3);
  EXPECT_EQ(e.episode.dt, 0.001);
  ASSERT_TRUE(e.episode.adaptation_window.has_value());
  EXPECT_EQ(*e.episode.adaptation_window, 0.5);
  EXPECT_EQ(e.episode.variation.initial_q, 0.01);  // the default variation
  EXPECT_EQ(e.episode.variation.initial_qd, 0.01);
  EXPECT_EQ(e.episode.variation.phase, 0.1);
  EXPECT_EQ(e.episode.variation.amplitude, 0.03);
  const EpisodeConfig w = ParseEpisodeConfig(Canonical("iiwa14"), "s.json");
  EXPECT_EQ(w.robot.trajectory, TrajectoryKind::kFigureEight);
  EXPECT_EQ(w.robot.nq, 7);
}

// the message of parsing the canonical configuration after `edit`, under `path`
std::string ErrorAfter(const std::function<void(json&)>& edit, const std::string& path = "") {
  json c = Canonical();
  edit(c);
  return ErrorOf([&] { ParseEpisodeConfig(c, "s.json", path); });
}

#define EXPECT_ERROR(edit, needle)                                             \
  EXPECT_NE(ErrorAfter([](json& c) { edit; }).find(needle), std::string::npos) \
      << ErrorAfter([](json& c) { edit; })

TEST(EpisodeSettingsTest, BadValuesNameTheirPath) {
  EXPECT_ERROR(c["robot"]["kp"][1] = -1.0, "s.json: robot.kp[1]: ");
  EXPECT_ERROR((c["robot"]["kd"] = {1.0, 2.0}), "robot.kd: must be an array of 3");
  EXPECT_ERROR(c["robot"]["trajectory"] = "circle", "robot.trajectory: ");
  EXPECT_ERROR(c["robot"]["figure_eight"]["size"][0] = "big", "robot.figure_eight.size[0]: ");
  EXPECT_ERROR(c["robot"].erase("period"), "robot.period: missing");
  EXPECT_ERROR(c["robot"]["bogus"] = 1, "robot.bogus: unknown key");
  EXPECT_ERROR(c["episode"]["dt"] = 0.5, "episode.dt: must be at most");
  EXPECT_ERROR(c["episode"]["pd_iterations"] = 9, "episode.pd_iterations: ");
  EXPECT_ERROR(c["episode"].erase("rk4"), "episode.rk4: missing");
  EXPECT_ERROR(c["episode"].erase("variation"), "episode.variation: missing");
  EXPECT_ERROR(c["episode"]["variation"]["amplitude"] = 0.9, "episode.variation.amplitude: ");
  EXPECT_ERROR(c["episode"]["variation"]["initial_q"] = -0.1, "episode.variation.initial_q: ");
  EXPECT_ERROR(c["noise"]["qd"] = -0.1, "noise.qd: ");
  EXPECT_ERROR(c["method"]["params"] = 3, "method.params: must be an object");
  EXPECT_ERROR(c["load"].erase("type"), "load.type: missing");
  EXPECT_ERROR(c["seed"] = -1, "seed: must be a non-negative integer");
  // under a prefix
  EXPECT_NE(ErrorAfter([](json& c) { c["robot"]["kp"][0] = "x"; }, "cells[3]")
                .find("s.json: cells[3].robot.kp[0]: "),
            std::string::npos);
}

TEST(EpisodeSettingsTest, GainScheduleFallsLinearlyAfterThePdIterations) {
  EpisodeSettings s;
  s.iterations = 5;
  s.pd_iterations = 1;
  s.final_gain_scale = 0.5;
  EXPECT_EQ(s.GainScale(0), 1.0);
  EXPECT_EQ(s.GainScale(1), 1.0);
  EXPECT_DOUBLE_EQ(s.GainScale(2), 1.0 - 0.5 / 3.0);
  EXPECT_DOUBLE_EQ(s.GainScale(4), 0.5);
  s.iterations = 2;  // one iteration after PD: the final scale at once
  EXPECT_EQ(s.GainScale(1), 0.5);
}

TEST(SensorFilterTest, GainAndAccelerationNoiseFollowTheFirstOrderLowPass) {
  const double dt = 0.001, fc = 20.0;
  EXPECT_EQ(sim::AccelerationFilterGain(0.0, dt), 1.0);
  const double alpha = dt / (dt + 1.0 / (2.0 * 3.141592653589793 * fc));
  EXPECT_EQ(sim::AccelerationFilterGain(fc, dt), alpha);
  EXPECT_NEAR(alpha, 0.11164, 1e-5);
  sim::SensorConfig c;
  c.qd_std = 0.01;
  c.qdd_cutoff_hz = fc;
  EXPECT_EQ(sim::AccelerationNoiseStd(c, dt),
            std::sqrt(2.0) * 0.01 / dt * std::sqrt(alpha / (2.0 - alpha)));
  // unfiltered: the difference of two independent noises over dt
  c.qdd_cutoff_hz = 0.0;
  EXPECT_DOUBLE_EQ(sim::AccelerationNoiseStd(c, dt), std::sqrt(2.0) * 0.01 / dt);
  c.qd_std = 0.0;
  EXPECT_EQ(sim::AccelerationNoiseStd(c, dt), 0.0);
}

TEST(SensorFilterTest, TheSensorsFilterWithTheSameGain) {
  // a velocity step of 1 rad/s over one step: the raw derivative 1/dt through the low-pass
  sim::SensorConfig c;
  c.qdd_cutoff_hz = 20.0;
  const double dt = 0.001;
  sim::SensorState sensors(c, 1, 3);
  sim::Measurement m;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(1), one = Eigen::VectorXd::Ones(1);
  sensors.Measure(zero, zero, zero, dt, &m);
  EXPECT_EQ(m.qdd[0], 0.0);
  sensors.Measure(zero, one, zero, dt, &m);
  const double alpha = sim::AccelerationFilterGain(c.qdd_cutoff_hz, dt);
  EXPECT_EQ(m.qdd[0], alpha * (1.0 / dt));
  sensors.Measure(zero, one, zero, dt, &m);
  EXPECT_EQ(m.qdd[0], alpha * (1.0 / dt) + alpha * (0.0 - alpha * (1.0 / dt)));
}

}  // namespace
}  // namespace adb::harness
