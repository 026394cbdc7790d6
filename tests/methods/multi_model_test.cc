// Tests for methods/multi_model_method.cc: context estimation and EM separation through real
// episodes of the 3-DOF arm, parameter errors, and allocation-free per-step code.

#include <gtest/gtest.h>

#include "common/config_error.h"
#include "fixture.h"
#include "harness/episode.h"
#include "harness/episode_config.h"
#include "harness/load_schedule.h"
#include "harness/sweep_config.h"
#include "learn/alloc_counter.h"  // tests/learn
#include "methods/builtin.h"
#include "sanitizers.h"

namespace adb::methods {
namespace {

using harness::CellOutcome;
using harness::CellSpec;
using harness::CellStatus;
using nlohmann::json;

CellSpec MakeCell(const std::string& method, const json& params, const json& load, double noise,
                  std::uint64_t seed, const json& episode) {
  const json robot =
      harness::ResolveRobotEntry(json{{"name", "arm3"}}, "", "robots[0]", test::AssetsDir());
  const harness::MethodRegistry& reg = BuiltinMethods();
  CellSpec c;
  c.id = "test";
  c.config = {{"robot", robot},
              {"method",
               {{"name", method},
                {"params", reg.ValidateParams(*reg.Find(method), params, "", "methods[0]")}}},
              {"load", harness::ResolveLoadEntry(load, "", "loads[0]", test::AssetsDir(), {robot})},
              {"noise", harness::ResolveNoiseEntry(noise, "", "noise[0]")},
              {"seed", seed},
              {"episode", harness::ResolveEpisodeSettings(episode, "", "episode")}};
  return c;
}

double Summary(const CellOutcome& o, const char* key) {
  const json& v = o.metrics["summary"][key];
  return v.is_number() ? v.get<double>() : -1.0;
}

// the estimator on its own: with the arm's true dynamics per context (none, 1 kg, 2 kg) and
// little noise, the HMM-filtered estimate is right almost always, and so are smoothing and Viterbi
TEST(MultiModelTest, TrueModelsWithHmmFindTheContext) {
  const json ep = {{"iterations", 2}, {"pd_iterations", 1}, {"series_points", 200}};
  const json params = {{"models", "true"}, {"variance", "constant"}, {"temporal", "hmm"}};
  const CellOutcome o = harness::RunEpisode(
      MakeCell("multi-model", params, "switch_3", 1e-4, 3, ep), BuiltinMethods());
  ASSERT_EQ(o.status, CellStatus::kOk) << o.error;
  EXPECT_GT(Summary(o, "context_accuracy"), 0.95);
  EXPECT_GT(Summary(o, "context_accuracy_smoothed"), 0.95);
  EXPECT_GT(Summary(o, "context_accuracy_viterbi"), 0.95);
  EXPECT_TRUE(o.metrics["summary"]["separation_accuracy"].is_null());
  // the episode switched, and the confusion matrix counts every observed sample
  const json& ctx = o.metrics["context"];
  ASSERT_EQ(ctx["confusion"].size(), 3u);
  long total = 0, diag = 0;
  int contexts_seen = 0;
  for (int i = 0; i < 3; ++i) {
    long row = 0;
    for (int j = 0; j < 3; ++j) row += ctx["confusion"][i][j].get<long>();
    contexts_seen += row > 0;
    total += row;
    diag += ctx["confusion"][i][i].get<long>();
  }
  EXPECT_EQ(total, ctx["samples"].get<long>());
  EXPECT_EQ(total, 2 * 4000 - 1);
  EXPECT_NEAR(static_cast<double>(diag) / total, Summary(o, "context_accuracy"), 1e-12);
  EXPECT_GE(contexts_seen, 2);
  // the series carry the estimate and the posterior at every recorded point
  ASSERT_TRUE(o.series.contains("posterior"));
  EXPECT_EQ(o.series["posterior"].size(), o.series["t"].size());
  EXPECT_EQ(o.series["posterior"][10].size(), 3u);
  EXPECT_EQ(o.series["viterbi_context"].size(), o.series["t"].size());
  EXPECT_EQ(o.series["estimated_context"].size(), o.series["t"].size());
}

// LWPR models learned in labeled phases tell two well-separated contexts apart online
TEST(MultiModelTest, LearnedModelsTellTwoContextsApart) {
  const json ep = {
      {"iterations", 1}, {"pd_iterations", 0}, {"training_iterations", 2}, {"series_points", 100}};
  const CellOutcome o = harness::RunEpisode(
      MakeCell("multi-model", json::object(), "switch_2", 1e-3, 1, ep), BuiltinMethods());
  ASSERT_EQ(o.status, CellStatus::kOk) << o.error;
  EXPECT_GT(Summary(o, "context_accuracy"), 0.9);
  EXPECT_GT(Summary(o, "context_accuracy_viterbi"), 0.9);
  EXPECT_LT(Summary(o, "feedback_ratio"), 0.5) << "the selected models carry the control";
  EXPECT_EQ(o.metrics["method"]["models"].size(), 2u);
  EXPECT_GT(o.metrics["method"]["models"][0]["updates"].get<long>(), 8000);
}

// hard-assignment EM from random per-sample labels (the paper's initialisation) moves towards
// the true separation of two well-separated contexts (none, 2 kg) on every seed
TEST(MultiModelTest, EmImprovesOnRandomPerSampleStarts) {
  const json ep = {{"iterations", 1}, {"pd_iterations", 0}, {"series_points", 100}};
  const json params = {{"em_iterations", 4}, {"collect_iterations", 3}, {"em_initial", "sample"}};
  for (const std::uint64_t seed : {1, 2, 3}) {
    const CellOutcome o = harness::RunEpisode(
        MakeCell("em-separation", params, "switch_2", 1e-3, seed, ep), BuiltinMethods());
    ASSERT_EQ(o.status, CellStatus::kOk) << o.error;
    const json& acc = o.metrics["separation"]["accuracy"];
    ASSERT_EQ(acc.size(), 5u) << "the initial assignment and one entry per EM iteration";
    EXPECT_LT(acc[0].get<double>(), 0.52) << "random initial responsibilities, seed " << seed;
    EXPECT_GT(Summary(o, "separation_accuracy"), acc[0].get<double>() + 0.05) << "seed " << seed;
    EXPECT_GT(Summary(o, "separation_accuracy"), 0.55) << "seed " << seed;
    EXPECT_DOUBLE_EQ(Summary(o, "separation_accuracy"), acc.back().get<double>());
    EXPECT_EQ(o.metrics["separation"]["samples"].get<long>(), 3 * 4000 - 1);
    EXPECT_TRUE(o.metrics["summary"]["context_accuracy"].is_number())
        << "online, through the matching";
  }
}

// the default initialisation, a random context per trajectory period, separates two
// well-separated contexts about 80 % on average (one EM run each, 6 iterations; with
// common/rng.h's draws the first 8 seeds average 0.787, the first 16 0.799, and 0.794 / 0.812
// with episode.variation off; the standard library's draws gave 0.82 on the first 8), and no
// seed stays near chance. Per-sample starts stall
// at about 0.68 on average: each region of the trajectory breaks the symmetry between the
// models on its own
TEST(MultiModelTest, EmSeparatesTwoContextsNear80Percent) {
  ADB_REPETITION_TEST("MultiModelTest.EmImprovesOnRandomPerSampleStarts");
  const json ep = {{"iterations", 1}, {"pd_iterations", 0}, {"series_points", 100}};
  const json params = {{"em_iterations", 6}, {"collect_iterations", 3}};
  double sum = 0.0;
  for (const std::uint64_t seed : {1, 2, 3, 4, 5, 6, 7, 8}) {
    const CellOutcome o = harness::RunEpisode(
        MakeCell("em-separation", params, "switch_2", 1e-3, seed, ep), BuiltinMethods());
    ASSERT_EQ(o.status, CellStatus::kOk) << o.error;
    const double a = Summary(o, "separation_accuracy");
    EXPECT_GT(a, 0.6) << "seed " << seed;
    sum += a;
  }
  EXPECT_GT(sum / 8, 0.75);
}

// coarse to fine: the coarse iterations run with wide fields (few of them), the models kept
// for control are trained with the configured ones
TEST(MultiModelTest, EmCoarseIterationsKeepConfiguredFinalModels) {
  const json ep = {{"iterations", 1}, {"pd_iterations", 0}, {"series_points", 100}};
  auto run = [&](const json& params, json* accuracy) {
    const CellOutcome o = harness::RunEpisode(
        MakeCell("em-separation", params, "switch_2", 1e-3, 1, ep), BuiltinMethods());
    EXPECT_EQ(o.status, CellStatus::kOk) << o.error;
    *accuracy = o.metrics["separation"]["accuracy"];
    long n = 0;
    for (const json& m : o.metrics["method"]["models"]) {
      for (const json& f : m["fields"]) n += f.get<long>();
    }
    return n;
  };
  json acc_fine, acc_coarse;
  const long fine =
      run({{"em_iterations", 3}, {"collect_iterations", 2}, {"train_online", false}}, &acc_fine);
  const long coarse_then_fine = run({{"em_iterations", 3},
                                     {"collect_iterations", 2},
                                     {"train_online", false},
                                     {"em_coarse_iterations", 2}},
                                    &acc_coarse);
  ASSERT_EQ(acc_coarse.size(), 4u);
  EXPECT_EQ(acc_coarse[0], acc_fine[0]) << "the same initial labels";
  EXPECT_NE(acc_coarse[1], acc_fine[1]) << "the first E-step follows other models";
  EXPECT_GT(fine, 20);
  EXPECT_GT(coarse_then_fine, fine / 2) << "the final models use the configured receptive fields";
}

// the pooled variance: every model is judged with the same input-dependent noise level
TEST(MultiModelTest, PooledLwprVarianceTellsTwoContextsApart) {
  const json ep = {
      {"iterations", 1}, {"pd_iterations", 0}, {"training_iterations", 2}, {"series_points", 100}};
  const CellOutcome o = harness::RunEpisode(
      MakeCell("multi-model", {{"variance", "lwpr_pooled"}}, "switch_2", 1e-3, 1, ep),
      BuiltinMethods());
  ASSERT_EQ(o.status, CellStatus::kOk) << o.error;
  EXPECT_GT(Summary(o, "context_accuracy"), 0.9);
}

// a method on discrete contexts paired with a continuous schedule is not applicable: those cells
// are planned with the method's reason, the others run
TEST(MultiModelTest, ContinuousScheduleIsNotApplicable) {
  const json doc = {
      {"name", "x"},
      {"robots", {"arm3"}},
      {"methods", {"pd", {{"name", "em-separation"}, {"params", {{"em_iterations", 2}}}}}},
      {"loads", {"switch_2", "drifting_mass"}},
      {"noise", {0}},
      {"seeds", {1u}}};
  const harness::Sweep sweep = harness::ParseSweep(
      doc, "sweep.json", BuiltinMethods(), harness::BuiltinSweepResolvers(), test::AssetsDir());
  // the grid plans every cell, the not-applicable one included
  EXPECT_EQ(sweep.cells.size(), 4u);
  ASSERT_EQ(sweep.not_applicable.size(), 1u);
  EXPECT_EQ(sweep.cells[sweep.not_applicable[0].index].not_applicable,
            sweep.not_applicable[0].not_applicable);
  EXPECT_EQ(sweep.not_applicable[0].labels.load, "drifting_mass");
  EXPECT_EQ(sweep.not_applicable[0].not_applicable,
            "works on discrete contexts; the continuous load schedule has none");
  // em-separation separates switching data: a static load is not applicable either, with its
  // own reason; multi-model applies to it
  json other = doc;
  other["methods"] = {"multi-model",
                      {{"name", "em-separation"}, {"params", {{"em_iterations", 2}}}}};
  other["loads"] = {"static_1kg"};
  const harness::Sweep s2 = harness::ParseSweep(
      other, "sweep.json", BuiltinMethods(), harness::BuiltinSweepResolvers(), test::AssetsDir());
  ASSERT_EQ(s2.not_applicable.size(), 1u);
  EXPECT_EQ(s2.cells.size(), 2u);
  EXPECT_EQ(s2.not_applicable[0].not_applicable.rfind("separates unlabeled data", 0), 0u)
      << s2.not_applicable[0].not_applicable;
}

// given `contexts`, multi-model applies only to a schedule whose contexts are exactly those
TEST(MultiModelTest, GivenContextsTheLoadMustHaveExactlyThose) {
  json doc = {
      {"name", "x"},
      {"robots", {"arm3"}},
      {"methods",
       {{{"name", "multi-model"}, {"params", {{"contexts", {"none", "point_1kg", "point_2kg"}}}}}}},
      {"loads", {"switch_3", "switch_2", "sudden_1kg"}},
      {"noise", {0}},
      {"seeds", {1u}}};
  const harness::Sweep sweep = harness::ParseSweep(
      doc, "sweep.json", BuiltinMethods(), harness::BuiltinSweepResolvers(), test::AssetsDir());
  ASSERT_EQ(sweep.cells.size(), 3u);
  EXPECT_EQ(sweep.cells[0].labels.load, "switch_3");
  EXPECT_EQ(sweep.cells[0].not_applicable, "");
  ASSERT_EQ(sweep.not_applicable.size(), 2u);
  for (const harness::SweepCell& c : sweep.not_applicable) {
    EXPECT_NE(c.not_applicable.find("labeled context"), std::string::npos) << c.not_applicable;
  }
  // absent, the parameter leaves the canonical parameters (and so every cell id) unchanged
  doc["methods"] = {"multi-model"};
  const harness::Sweep plain = harness::ParseSweep(
      doc, "sweep.json", BuiltinMethods(), harness::BuiltinSweepResolvers(), test::AssetsDir());
  EXPECT_FALSE(plain.cells[0].spec.config["method"]["params"].contains("contexts"));
}

TEST(MultiModelTest, BadParametersAreClearErrors) {
  const harness::MethodRegistry& reg = BuiltinMethods();
  auto message = [&](const char* method, const json& params) -> std::string {
    try {
      reg.ValidateParams(*reg.Find(method), params, "sweep.json", "methods[2]");
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "(no error)";
  };
  EXPECT_EQ(message("multi-model", {{"stay_probability", 1.5}}),
            "sweep.json: methods[2].params.stay_probability: must be in [0, 1], got 1.5");
  EXPECT_NE(message("multi-model", {{"stay_probability", -0.1}})
                .find("stay_probability: must be in [0, 1]"),
            std::string::npos);
  EXPECT_EQ(message("multi-model", {{"sigma", 0}}),
            "sweep.json: methods[2].params.sigma: must be positive, got 0");
  EXPECT_NE(message("em-separation", {{"sigma", -1.0}}).find("sigma: must be positive"),
            std::string::npos);
  EXPECT_NE(message("multi-model", {{"variance", "pooled"}})
                .find("variance: must be \"lwpr\" or \"lwpr_pooled\" or \"constant\""),
            std::string::npos);
  EXPECT_NE(
      message("em-separation", {{"em_coarse_scale", 0}}).find("em_coarse_scale: must be in (0, 1]"),
      std::string::npos);
  EXPECT_NE(message("em-separation", {{"em_coarse_iterations", -1}})
                .find("em_coarse_iterations: must be at least 0"),
            std::string::npos);
  EXPECT_NE(message("em-separation", {{"em_initial", "block"}})
                .find("em_initial: must be \"period\" or \"sample\""),
            std::string::npos);
  EXPECT_NE(message("multi-model", {{"temporal", "kalman"}})
                .find("temporal: must be \"hmm\" or \"none\""),
            std::string::npos);
  EXPECT_NE(
      message("multi-model", {{"models", "true"}}).find("params: variance: must be \"constant\""),
      std::string::npos);
  EXPECT_NE(
      message("em-separation", {{"em_iterations", 0}}).find("em_iterations: must be at least 1"),
      std::string::npos);
  EXPECT_NE(message("multi-model", {{"lwpr", {{"w_gen", 1.5}}}}).find("w_gen"), std::string::npos);
  // K = 0: a continuous schedule has no discrete contexts
  const json ep = {{"iterations", 1}, {"pd_iterations", 0}};
  try {
    harness::RunEpisode(MakeCell("multi-model", json::object(), "drifting_mass", 0, 1, ep),
                        BuiltinMethods());
    ADD_FAILURE() << "no error for K = 0";
  } catch (const std::exception& e) {
    EXPECT_NE(
        std::string(e.what()).find("K: the method needs a load schedule with discrete contexts"),
        std::string::npos)
        << e.what();
  }
}

// Control and Observe of a trained multi-model allocate nothing (Eigen and std containers)
TEST(MultiModelTest, PerStepCodeDoesNotAllocate) {
  const sim::ArmModel arm = test::MakeThreeLinkArm();
  const json robot =
      harness::ResolveRobotEntry(json{{"name", "arm3"}}, "", "robots[0]", test::AssetsDir());
  const json load =
      harness::ResolveLoadEntry("switch_3", "", "loads[0]", test::AssetsDir(), {robot});
  harness::LoadSchedule schedule(load, arm, 1);
  for (const char* temporal : {"hmm", "none"}) {
    for (const char* ff : {"argmax", "mixture"}) {
      const harness::MethodRegistry& reg = BuiltinMethods();
      harness::MethodContext ctx;
      ctx.arm = &arm;
      ctx.params = reg.ValidateParams(
          *reg.Find("multi-model"),
          {{"temporal", temporal}, {"feedforward", ff}, {"train_online", false}}, "", "");
      ctx.kp = VectorUpTo7d::Constant(3, 100.0);
      ctx.kd = VectorUpTo7d::Constant(3, 10.0);
      ctx.state_scale = Eigen::VectorXd::Ones(9);
      ctx.torque_scale = Eigen::VectorXd::Ones(3);
      for (int c = 0; c < schedule.num_contexts(); ++c) {
        ctx.contexts.push_back(schedule.context_payloads(c));
        ctx.context_names.push_back(schedule.context_name(c));
      }
      ctx.episode_steps = 200;
      std::unique_ptr<harness::Method> m = reg.Find("multi-model")->make(ctx);
      // a little labeled data per context
      std::vector<harness::TrainingSet> sets;
      Rng rng(4);
      for (const harness::TrainingRequest& r : m->TrainingPhases()) {
        harness::TrainingSet set{r, {}};
        for (int i = 0; i < 200; ++i) {
          harness::Sample s;
          s.q = s.qd = s.qdd = s.tau = VectorUpTo7d::Zero(3);
          for (int j = 0; j < 3; ++j) {
            s.q[j] = rng.Uniform(-1, 1);
            s.qd[j] = rng.Uniform(-1, 1);
            s.qdd[j] = rng.Uniform(-1, 1);
            s.tau[j] = s.q[j] + r.context;
          }
          set.samples.push_back(s);
        }
        sets.push_back(set);
      }
      m->Train(sets);
      harness::ControlInput in;
      in.q = in.qd = in.qdd = in.q_des = in.qd_des = in.qdd_des = VectorUpTo7d::Constant(3, 0.1);
      harness::ControlOutput out;
      out.tau_ff = out.tau_fb = VectorUpTo7d::Zero(3);
      harness::Sample s = sets[1].samples[5];
      Eigen::VectorXd pred(3);
      test::StartCountingAllocations();
#ifdef ADB_CHECK_MALLOC
      Eigen::internal::set_is_malloc_allowed(false);
#endif
      for (int k = 0; k < 50; ++k) {
        m->Control(in, &out);
        m->Observe(s, k % 2 == 0, pred);
        (void)m->EstimatedContext();
      }
#ifdef ADB_CHECK_MALLOC
      Eigen::internal::set_is_malloc_allowed(true);
#endif
      EXPECT_EQ(test::StopCountingAllocations(), 0) << temporal << " " << ff;
      EXPECT_EQ(m->EstimatedContext(), 1) << "the sample's own context";
      EXPECT_EQ(m->OfflineContextEstimates().size(), 2u);
    }
  }
}

}  // namespace
}  // namespace adb::methods
