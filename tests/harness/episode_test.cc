// Tests for harness/episode.cc: physics sanity of the baseline methods through the harness.

#include "harness/episode.h"

#include <gtest/gtest.h>

#include "canonical_cell.h"
#include "fixture.h"
#include "methods/builtin.h"

namespace adb::harness {
namespace {

using nlohmann::json;

CellSpec MakeCell(const std::string& robot, const std::string& method, const json& load,
                  const json& noise, std::uint64_t seed, const json& episode,
                  const json& robot_overrides = json::object()) {
  json r = robot_overrides;
  if (robot.find(".urdf") != std::string::npos) {
    r["urdf"] = robot;
  } else {
    r["name"] = robot;
  }
  return CanonicalCell(r, method, load, noise, seed, episode);
}

double Summary(const CellOutcome& o, const char* key) {
  return o.metrics["summary"][key].get<double>();
}

TEST(EpisodeTest, OracleTracksFarBetterThanPd) {
  const json ep = {{"iterations", 3}, {"pd_iterations", 1}};
  const CellOutcome pd =
      RunEpisode(MakeCell("arm3", "pd", "static_1kg", 0, 1, ep), methods::BuiltinMethods());
  const CellOutcome oracle =
      RunEpisode(MakeCell("arm3", "oracle", "static_1kg", 0, 1, ep), methods::BuiltinMethods());
  ASSERT_EQ(pd.status, CellStatus::kOk) << pd.error;
  ASSERT_EQ(oracle.status, CellStatus::kOk) << oracle.error;
  EXPECT_LT(Summary(oracle, "tracking_error"), 0.01 * Summary(pd, "tracking_error"));
  EXPECT_DOUBLE_EQ(Summary(pd, "feedback_ratio"), 1.0);
  EXPECT_LT(Summary(oracle, "feedback_ratio"), 0.05);
  EXPECT_LT(Summary(oracle, "nmse"), 1e-6) << "the true model predicts the applied torque";
  EXPECT_TRUE(pd.metrics["summary"]["nmse"].is_null()) << "pd has no torque model";
}

// the papers' Fig. 3: nMSE falls, feedback ratio drops well below PD's 1.0, tracking improves
// after the switch to composite control
TEST(EpisodeTest, LwprLearnsTheThreeDofArmAndTakesOverFromFeedback) {
  const json ep = {{"iterations", 12}, {"pd_iterations", 3}};
  const CellOutcome o =
      RunEpisode(MakeCell("arm3", "lwpr", "static_1kg", 0, 1, ep), methods::BuiltinMethods());
  ASSERT_EQ(o.status, CellStatus::kOk) << o.error;
  const json& it = o.metrics["per_iteration"];
  ASSERT_EQ(it.size(), 12u);
  EXPECT_LT(Summary(o, "nmse"), 0.05);
  EXPECT_LT(Summary(o, "feedback_ratio"), 0.3);
  auto mean_tracking = [&](int k) {
    double s = 0;
    for (const json& v : it[k]["tracking_error"]) s += v.get<double>();
    return s / it[k]["tracking_error"].size();
  };
  EXPECT_LT(mean_tracking(11), 0.2 * mean_tracking(2)) << "composite control must beat PD";
  double nmse_first = 0;
  for (const json& v : it[0]["nmse"]) nmse_first += v.get<double>() / 3;
  EXPECT_GT(nmse_first, Summary(o, "nmse")) << "nMSE falls as training proceeds";
  EXPECT_GT(o.metrics["method"]["fields"][0].get<int>(), 0);
}

TEST(EpisodeTest, SameCellSameNumbersDifferentSeedDifferent) {
  const json ep = {{"iterations", 2}, {"pd_iterations", 1}, {"series_points", 100}};
  const CellSpec a = MakeCell("arm3", "lwpr", "switch_3", 0.001, 7, ep);
  const CellOutcome o1 = RunEpisode(a, methods::BuiltinMethods());
  const CellOutcome o2 = RunEpisode(a, methods::BuiltinMethods());
  EXPECT_EQ(o1.metrics.dump(), o2.metrics.dump());
  EXPECT_EQ(o1.series.dump(), o2.series.dump());
  const CellOutcome o3 =
      RunEpisode(MakeCell("arm3", "lwpr", "switch_3", 0.001, 8, ep), methods::BuiltinMethods());
  EXPECT_NE(o1.metrics.dump(), o3.metrics.dump());
}

TEST(EpisodeTest, SuddenSwitchRecordsSegmentsAndAdaptationTime) {
  const json ep = {{"iterations", 4}, {"pd_iterations", 0}};
  const CellOutcome o =
      RunEpisode(MakeCell("arm3", "oracle", "sudden_1kg", 0, 1, ep), methods::BuiltinMethods());
  ASSERT_EQ(o.status, CellStatus::kOk) << o.error;
  const json& seg = o.metrics["segments"];
  ASSERT_EQ(seg.size(), 2u);
  EXPECT_DOUBLE_EQ(seg[1]["start"].get<double>(), 6.0);
  EXPECT_EQ(seg[1]["payload"], "point_1kg");
  EXPECT_TRUE(seg[1]["settling_time"].is_number());
  // 6 s before the switch are fewer than four 4 s windows: no settled "before", so no
  // adaptation time and no error ratio, and the segment says why
  EXPECT_TRUE(seg[0]["before"].is_null());
  EXPECT_EQ(seg[0]["before_reason"], "first segment");
  EXPECT_TRUE(seg[1]["before"].is_null());
  EXPECT_EQ(seg[1]["before_reason"], "previous segment shorter than four windows");
  EXPECT_TRUE(seg[1]["adaptation_time"].is_null());
  EXPECT_TRUE(seg[1]["switch_error_ratio"].is_null());
  // the payload shows in the mass series
  const json& mass = o.series["payload_mass"];
  EXPECT_DOUBLE_EQ(mass.front().get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(mass.back().get<double>(), 1.0);
}

TEST(EpisodeTest, AdaptationTimeIsRecoveryToTheLevelBeforeTheSwitch) {
  // arm3 (4 s period): the 1 kg mass 6 periods in, 5 periods after it
  const json ep = {{"iterations", 11}, {"pd_iterations", 3}};
  const CellOutcome oracle = RunEpisode(MakeCell("arm3", "oracle", "sudden_1kg_settled", 0, 1, ep),
                                        methods::BuiltinMethods());
  const CellOutcome pd =
      RunEpisode(MakeCell("arm3", "pd", "sudden_1kg_settled", 0, 1, ep), methods::BuiltinMethods());
  ASSERT_EQ(oracle.status, CellStatus::kOk) << oracle.error;
  ASSERT_EQ(pd.status, CellStatus::kOk) << pd.error;
  const json& so = oracle.metrics["segments"][1];
  const json& sp = pd.metrics["segments"][1];
  ASSERT_TRUE(so["before"].is_object()) << so.dump();
  EXPECT_GT(so["before"]["settled_error"].get<double>(), 0.0);
  // the oracle knows the load at once: back in the band at once
  EXPECT_EQ(so["censored"], false);
  EXPECT_LT(so["adaptation_time"].get<double>(), 0.5);
  // PD after a load is added tracks worse for good: censored at the observed length, not 0
  EXPECT_EQ(sp["censored"], true) << sp.dump();
  EXPECT_NEAR(sp["adaptation_time"].get<double>(),
              sp["end"].get<double>() - sp["start"].get<double>(), 0.011);
  EXPECT_GT(sp["switch_error_ratio"].get<double>(), 1.2);
  EXPECT_EQ(pd.metrics["summary"]["adaptation_recovered"], 0.0);
  EXPECT_TRUE(pd.metrics["summary"]["adaptation_time"].is_null());
}

TEST(EpisodeTest, SevenDofTaskSpaceErrorIsReported) {
  const json ep = {{"iterations", 1}, {"pd_iterations", 1}, {"series_points", 50}};
  const CellOutcome pd =
      RunEpisode(MakeCell("iiwa14", "pd", "static_1kg", 0, 1, ep), methods::BuiltinMethods());
  const CellOutcome oracle =
      RunEpisode(MakeCell("iiwa14", "oracle", "static_1kg", 0, 1, ep), methods::BuiltinMethods());
  ASSERT_EQ(pd.status, CellStatus::kOk) << pd.error;
  EXPECT_GT(Summary(pd, "task_space_error"), 0.01);
  EXPECT_LT(Summary(oracle, "task_space_error"), 0.1 * Summary(pd, "task_space_error"));
  EXPECT_TRUE(pd.series.contains("task_space_error"));
}

TEST(EpisodeTest, UnstableGainsAreRecordedAsDivergedNotThrown) {
  const json ep = {{"iterations", 2}, {"pd_iterations", 2}};
  const json stiff = {{"kp", {1e7, 1e7, 1e7}}, {"kd", {1e5, 1e5, 1e5}}};
  // an arm whose actuators never saturate, with gains far beyond explicit integration's bound
  const CellOutcome o = RunEpisode(
      MakeCell(test::TestData("robots/arm3_unlimited.urdf"), "pd", "static_1kg", 0, 1, ep, stiff),
      methods::BuiltinMethods());
  EXPECT_EQ(o.status, CellStatus::kDiverged);
  EXPECT_TRUE(o.metrics["diverged_at"].is_number());
  EXPECT_LT(o.metrics["diverged_at"].get<double>(), 8.0);
  EXPECT_FALSE(o.error.empty());
}

TEST(EpisodeTest, ComputedTorqueOracleTracksLikeTheCompositeOne) {
  const json ep = {{"iterations", 2}, {"pd_iterations", 0}};
  CellSpec c = MakeCell("arm3", "oracle", "static_1kg", 0, 1, ep);
  c.config["method"]["params"]["controller"] = "computed_torque";
  const CellOutcome ct = RunEpisode(c, methods::BuiltinMethods());
  const CellOutcome pd =
      RunEpisode(MakeCell("arm3", "pd", "static_1kg", 0, 1, ep), methods::BuiltinMethods());
  ASSERT_EQ(ct.status, CellStatus::kOk) << ct.error;
  EXPECT_LT(Summary(ct, "tracking_error"), 1e-3 * Summary(pd, "tracking_error"));
}

// a method that asks for one labeled phase per context and records what it was given
class RecordingMethod final : public Method {
 public:
  explicit RecordingMethod(const MethodContext& ctx, std::vector<TrainingSet>* sink,
                           std::vector<Sample>* observed = nullptr)
      : ctx_(ctx), kp_(ctx.kp), kd_(ctx.kd), sink_(sink), observed_(observed) {}
  std::vector<TrainingRequest> TrainingPhases() const override {
    std::vector<TrainingRequest> r;
    for (std::size_t k = 0; k < ctx_.contexts.size(); ++k) {
      r.push_back({ctx_.context_names[k], ctx_.contexts[k], static_cast<int>(k), 1});
    }
    return r;
  }
  void Train(const std::vector<TrainingSet>& sets) override { *sink_ = sets; }
  void Control(const ControlInput& in, ControlOutput* out) override {
    out->tau_ff.setZero(kp_.size());
    out->tau_fb = kp_.cwiseProduct(in.q_des - in.q) + kd_.cwiseProduct(in.qd_des - in.qd);
  }
  bool Observe(const Sample& s, bool, Eigen::Ref<Eigen::VectorXd>) override {
    if (observed_ != nullptr) observed_->push_back(s);
    return false;
  }

 private:
  MethodContext ctx_;
  VectorUpTo7d kp_, kd_;
  std::vector<TrainingSet>* sink_;
  std::vector<Sample>* observed_;
};

TEST(EpisodeTest, LabeledTrainingPhasesRunUnderEachContextAndAreTimedSeparately) {
  std::vector<TrainingSet> sets;
  MethodRegistry registry;
  MethodInfo info;
  info.name = "recording";
  info.make = [&sets](const MethodContext& ctx) {
    return std::make_unique<RecordingMethod>(ctx, &sets);
  };
  registry.Register(info);
  CellSpec c = MakeCell("arm3", "pd", "switch_3", 0, 1, {{"iterations", 1}, {"pd_iterations", 1}});
  c.config["method"] = {{"name", "recording"}, {"params", json::object()}};
  const CellOutcome o = RunEpisode(c, registry);
  ASSERT_EQ(o.status, CellStatus::kOk) << o.error;
  ASSERT_EQ(sets.size(), 3u);
  EXPECT_EQ(sets[0].request.label, "none");
  EXPECT_EQ(sets[2].request.label, "point_2kg");
  // one period of 4 s at 1 ms, less the first step that completes no sample
  EXPECT_EQ(sets[1].samples.size(), 3999u);
  EXPECT_GT(o.timing["training_wall_s"].get<double>(), 0.0);
  // the thread's CPU time: positive, and no more than the wall time the cell took
  EXPECT_GT(o.timing["cpu_s"].get<double>(), 0.0);
  EXPECT_LE(o.timing["cpu_s"].get<double>(), o.timing["wall_s"].get<double>() + 0.01);
  // the heavier payload needs more torque to follow the same trajectory under PD
  auto mean_abs_tau = [](const TrainingSet& s) {
    double sum = 0;
    for (const Sample& x : s.samples) sum += std::abs(x.tau[0]);
    return sum / s.samples.size();
  };
  EXPECT_GT(mean_abs_tau(sets[2]), mean_abs_tau(sets[0]) + 1.0);
}

TEST(EpisodeTest, TrainingAndTestStepsGiveTheSameSamplesForTheSameRun) {
  // one labeled phase under the static schedule's payload, then a test episode of the same
  // length under the same payload and the same pure-PD command: one step loop, one sample
  std::vector<TrainingSet> sets;
  std::vector<Sample> observed;
  MethodRegistry registry;
  MethodInfo info;
  info.name = "recording";
  info.make = [&](const MethodContext& ctx) {
    return std::make_unique<RecordingMethod>(ctx, &sets, &observed);
  };
  registry.Register(info);
  // the variation off: the training phase and the test episode start from the same state
  CellSpec c = MakeCell("arm3", "pd", "static_1kg", 0, 1,
                        {{"iterations", 1}, {"pd_iterations", 1}, {"variation", "off"}});
  c.config["method"] = {{"name", "recording"}, {"params", json::object()}};
  const CellOutcome o = RunEpisode(c, registry);
  ASSERT_EQ(o.status, CellStatus::kOk) << o.error;
  ASSERT_EQ(sets.size(), 1u);
  ASSERT_EQ(sets[0].samples.size(), 3999u);
  ASSERT_EQ(observed.size(), sets[0].samples.size());
  for (std::size_t k = 0; k < observed.size(); k += 97) {
    const Sample& a = sets[0].samples[k];
    const Sample& b = observed[k];
    EXPECT_EQ(a.q, b.q) << "sample " << k;
    EXPECT_EQ(a.qd, b.qd) << "sample " << k;
    EXPECT_EQ(a.qdd, b.qdd) << "sample " << k;
    EXPECT_EQ(a.tau, b.tau) << "sample " << k;
  }
  EXPECT_GT(sets[0].samples.back().tau.norm(), 0.0);
}

// a method with two online training phases of 2 periods, the first under PD: it records what
// the harness showed it and when the feed-forward was on
class OnlineTrainingMethod final : public Method {
 public:
  struct Log {
    std::vector<int> observed_per_phase = std::vector<int>(2, 0);
    std::vector<int> ff_steps_per_phase = std::vector<int>(2, 0);
    std::vector<int> first_ff_iteration = std::vector<int>(2, -1);
    std::vector<std::size_t> recorded;
  };
  OnlineTrainingMethod(const MethodContext& ctx, Log* log)
      : ctx_(ctx), kp_(ctx.kp), kd_(ctx.kd), log_(log) {}
  std::vector<TrainingRequest> TrainingPhases() const override {
    std::vector<TrainingRequest> r;
    for (int k = 0; k < 2; ++k) {
      TrainingRequest t{"phase" + std::to_string(k), {}, -1, 2};
      t.online = true;
      t.pd_iterations = 1;
      r.push_back(t);
    }
    return r;
  }
  void ObserveTraining(int phase, const Sample&) override { ++log_->observed_per_phase[phase]; }
  void Train(const std::vector<TrainingSet>& sets) override {
    for (const TrainingSet& s : sets) log_->recorded.push_back(s.samples.size());
  }
  void Control(const ControlInput& in, ControlOutput* out) override {
    out->tau_ff.setZero(kp_.size());
    if (in.training_phase >= 0 && in.feedforward_enabled) {
      ++log_->ff_steps_per_phase[in.training_phase];
      if (log_->first_ff_iteration[in.training_phase] < 0) {
        log_->first_ff_iteration[in.training_phase] = in.iteration;
      }
    }
    out->tau_fb = kp_.cwiseProduct(in.q_des - in.q) + kd_.cwiseProduct(in.qd_des - in.qd);
  }
  bool Observe(const Sample&, bool, Eigen::Ref<Eigen::VectorXd>) override { return false; }

 private:
  MethodContext ctx_;
  VectorUpTo7d kp_, kd_;
  Log* log_;
};

// online phases: every sample reaches ObserveTraining as it comes and is still recorded for
// Train; the feed-forward is on from period pd_iterations, with the phase's index
TEST(EpisodeTest, OnlineTrainingPhasesShowEverySampleAndEnableTheFeedForwardAfterPd) {
  OnlineTrainingMethod::Log log;
  MethodRegistry registry;
  MethodInfo info;
  info.name = "online";
  info.make = [&log](const MethodContext& ctx) {
    return std::make_unique<OnlineTrainingMethod>(ctx, &log);
  };
  registry.Register(info);
  CellSpec c =
      MakeCell("arm3", "pd", "static_1kg", 0, 1, {{"iterations", 1}, {"pd_iterations", 1}});
  c.config["method"] = {{"name", "online"}, {"params", json::object()}};
  const CellOutcome o = RunEpisode(c, registry);
  ASSERT_EQ(o.status, CellStatus::kOk) << o.error;
  // two periods of 4 s at 1 ms, less the first step
  EXPECT_EQ(log.observed_per_phase, (std::vector<int>{7999, 7999}));
  EXPECT_EQ(log.recorded, (std::vector<std::size_t>{7999, 7999}));
  // the second period of each phase under the method's feed-forward
  EXPECT_EQ(log.ff_steps_per_phase, (std::vector<int>{4000, 4000}));
  EXPECT_EQ(log.first_ff_iteration, (std::vector<int>{1, 1}));
}

TEST(EpisodeTest, MultiModelCellsWithTrainingPhasesAreDeterministic) {
  const json ep = {
      {"iterations", 2}, {"pd_iterations", 1}, {"series_points", 50}, {"training_iterations", 1}};
  const CellSpec a = MakeCell("arm3", "multi-model", "switch_3", 0.001, 3, ep);
  const CellOutcome o1 = RunEpisode(a, methods::BuiltinMethods());
  const CellOutcome o2 = RunEpisode(a, methods::BuiltinMethods());
  ASSERT_EQ(o1.status, CellStatus::kOk) << o1.error;
  EXPECT_EQ(o1.metrics.dump(), o2.metrics.dump());
  EXPECT_EQ(o1.series.dump(), o2.series.dump());
  EXPECT_TRUE(o1.metrics["summary"]["context_accuracy"].is_number());
}

}  // namespace
}  // namespace adb::harness
