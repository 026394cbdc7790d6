// Tests for harness/episode_step.cc: the control step shared by training and test phases.

#include "harness/episode_step.h"

#include <gtest/gtest.h>

#include <vector>

#include "fixture.h"
#include "harness/episode_config.h"
#include "harness/episode_settings.h"
#include "learn/alloc_counter.h"  // tests/learn
#include "sim/urdf_loader.h"

namespace adb::harness {
namespace {

using nlohmann::json;

// PD on the measured state, with the feedback split out
class PdMethod final : public Method {
 public:
  explicit PdMethod(const RobotSettings& r) : kp_(r.kp), kd_(r.kd) {}
  void Control(const ControlInput& in, ControlOutput* out) override {
    out->tau_fb =
        in.gain_scale * (kp_.cwiseProduct(in.q_des - in.q) + kd_.cwiseProduct(in.qd_des - in.qd));
  }
  bool Observe(const Sample&, bool, Eigen::Ref<Eigen::VectorXd>) override { return false; }

 private:
  VectorUpTo7d kp_, kd_;
};

// keeps copies of what each step showed
class Keep final : public StepObserver {
 public:
  void Observe(const StepState& s) override {
    if (!keep) return;
    ks.push_back(s.k);
    has_sample.push_back(s.has_sample);
    samples.push_back(*s.sample);
    measured.push_back(*s.measurement);
    applied.push_back(*s.tau);
    sample_torque.push_back(*s.sample_torque);
  }
  bool keep = true;
  std::vector<long> ks;
  std::vector<bool> has_sample;
  std::vector<Sample> samples;
  std::vector<sim::Measurement> measured;
  std::vector<Eigen::VectorXd> applied, sample_torque;
};

struct Rig {
  Rig()
      : config(ParseEpisodeConfig(
            {{"robot", ResolveRobotEntry("arm3", "", "robots[0]", test::AssetsDir())},
             {"method", {{"name", "pd"}, {"params", json::object()}}},
             {"load", {{"name", "none"}, {"type", "static"}, {"payload", nullptr}}},
             {"noise", ResolveNoiseEntry(0.001, "", "noise[0]")},
             {"seed", 5},
             {"episode", ResolveEpisodeSettings(nullptr, "", "episode")}},
            "", "")),
        arm(sim::ParseArmModel(config.robot.urdf_xml, config.robot.urdf)),
        trajectory(Trajectory::JointSines(config.robot.q0, config.robot.amplitude,
                                          config.robot.period, config.episode.dt)),
        plant(arm, Options(arm, config.episode.dt)),
        sensors(config.noise.sensors, arm.nq, config.seed),
        method(config.robot),
        step(arm, trajectory, &plant, &sensors, &method, config.episode.dt, 3.0) {}
  static sim::PlantOptions Options(const sim::ArmModel& arm, double dt) {
    sim::PlantOptions o;
    o.dt = dt;
    o.payload_links = {arm.nq - 1};
    return o;
  }
  EpisodeConfig config;
  sim::ArmModel arm;
  Trajectory trajectory;
  sim::BulletPlant plant;
  sim::SensorState sensors;
  PdMethod method;
  EpisodeStep step;
};

TEST(EpisodeStepTest, TheSampleJoinsThePreviousStateThisAccelerationAndTheAppliedTorque) {
  Rig rig;
  rig.step.Reset();
  Keep keep;
  std::string why;
  for (long k = 0; k < 50; ++k) ASSERT_TRUE(rig.step.Run(k, {0, 1.0, false}, &keep, &why)) << why;
  ASSERT_EQ(keep.ks.size(), 50u);
  EXPECT_FALSE(keep.has_sample[0]);
  for (std::size_t k = 1; k < 50; ++k) {
    ASSERT_TRUE(keep.has_sample[k]);
    const Sample& s = keep.samples[k];
    EXPECT_EQ(s.q, keep.measured[k - 1].q);
    EXPECT_EQ(s.qd, keep.measured[k - 1].qd);
    EXPECT_EQ(s.qdd, keep.measured[k].qdd);
    EXPECT_EQ(s.tau, keep.measured[k].tau);
    // no torque noise: the measured torque is the one applied over the sample
    EXPECT_EQ(keep.sample_torque[k], keep.applied[k - 1]);
    EXPECT_EQ(s.tau, keep.applied[k - 1]);
  }
  EXPECT_GT(keep.applied[10].norm(), 0.0);
  // a new phase starts without a previous sample and with the plant back at the start
  rig.step.Reset();
  Keep again;
  ASSERT_TRUE(rig.step.Run(0, {0, 1.0, false}, &again, &why));
  EXPECT_FALSE(again.has_sample[0]);
  EXPECT_EQ(again.measured[0].qdd.norm(), 0.0);
}

TEST(EpisodeStepTest, AStepAllocatesNothing) {
  if (!test::AllocationsAreCounted()) GTEST_SKIP() << "allocations are not counted here";
  Rig rig;
  rig.step.Reset();
  Keep quiet;
  quiet.keep = false;
  std::string why;
  for (long k = 0; k < 10; ++k) ASSERT_TRUE(rig.step.Run(k, {0, 1.0, false}, &quiet, &why));
  test::StartCountingAllocations();
  bool ok = true;
  for (long k = 10; k < 1010; ++k) ok &= rig.step.Run(k, {1, 0.8, true}, &quiet, &why);
  EXPECT_EQ(test::StopCountingAllocations(), 0);
  EXPECT_TRUE(ok) << why;
}

TEST(EpisodeStepTest, ADivergingPlantIsReported) {
  Rig rig;
  rig.step.Reset();
  Keep keep;
  std::string why;
  // a start far beyond the joints' velocity limits
  Eigen::VectorXd q = rig.config.robot.q0, qd = Eigen::VectorXd::Constant(rig.arm.nq, 1e3);
  rig.plant.Reset(q, qd);
  EXPECT_FALSE(rig.step.Run(0, {0, 1.0, false}, &keep, &why));
  EXPECT_NE(why.find("velocity"), std::string::npos) << why;
}

}  // namespace
}  // namespace adb::harness
