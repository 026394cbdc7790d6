// Tests for compare/compare.cc: verdicts on synthetic result sets with a planted regression, a
// planted improvement and pure noise (power and false-alarm rate over repeated trials), status
// changes, missing items, and the loaders' errors.

#include "compare/compare.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "common/config_error.h"
#include "sanitizers.h"

namespace adb::compare {
namespace {

namespace fs = std::filesystem;

// n log-normal values around `median` with coefficient of variation about `cv`
std::vector<double> Noisy(std::mt19937_64& rng, int n, double median, double cv) {
  std::normal_distribution<double> normal(0.0, cv);
  std::vector<double> v(n);
  for (double& x : v) x = median * std::exp(normal(rng));
  return v;
}

// an ok arm3 lwpr cell at noise 0 (out of line: GCC 12 warns falsely, -Wrestrict, on short
// string assignments inlined into the template below)
[[gnu::noinline]] CellRecord Proto() {
  CellRecord c;
  c.robot = "arm3";
  c.method = "lwpr";
  c.noise = "0";
  c.status = "ok";
  return c;
}

// a result set of `groups` groups (load "l<g>") x `seeds` seeds with two metrics, nmse and
// context_accuracy; `shift(g, metric)` multiplies the median of a group's metric
template <typename Shift>
ResultSet MakeSet(std::mt19937_64& rng, int groups, int seeds, double cv, Shift shift) {
  ResultSet set;
  set.dir = "synthetic";
  std::vector<std::vector<double>> nmse(groups), acc(groups);
  for (int g = 0; g < groups; ++g) {
    nmse[g] = Noisy(rng, seeds, 0.1 * shift(g, "nmse"), cv);
    acc[g] = Noisy(rng, seeds, 0.8 * shift(g, "context_accuracy"), cv);
  }
  for (int g = 0; g < groups; ++g) {
    for (int s = 0; s < seeds; ++s) {
      CellRecord c = Proto();
      c.id = std::string("g").append(std::to_string(g)).append("s").append(std::to_string(s));
      c.load = std::string("l").append(std::to_string(g));
      c.seed = static_cast<std::uint64_t>(s + 1);
      c.scalars = {{"nmse", nmse[g][s]}, {"context_accuracy", acc[g][s]}};
      set.cells.push_back(c);
    }
  }
  return set;
}

const Comparison* Find(const Report& r, const std::string& group, const std::string& metric) {
  for (const Item& item : r.items) {
    if (item.name != group) continue;
    for (const Comparison& c : item.comparisons)
      if (c.quantity == metric) return &c;
  }
  return nullptr;
}

TEST(CompareTest, DirectionsOfTheMetrics) {
  EXPECT_EQ(MetricDirection("nmse"), Direction::kLowerBetter);
  EXPECT_EQ(MetricDirection("adaptation_time"), Direction::kLowerBetter);
  EXPECT_EQ(MetricDirection("task_space_error"), Direction::kLowerBetter);
  EXPECT_EQ(MetricDirection("context_accuracy_viterbi"), Direction::kHigherBetter);
  EXPECT_EQ(MetricDirection("separation_accuracy"), Direction::kHigherBetter);
  EXPECT_EQ(MetricDirection("something_else"), Direction::kUnknown);
}

TEST(CompareTest, SeparatedSamplesRegressOrImproveByDirection) {
  const CompareOptions o;
  const std::vector<double> base{1.0, 1.01, 0.99, 1.02, 0.98}, worse{1.2, 1.21, 1.19, 1.22, 1.18};
  const Comparison up = CompareSamples("nmse", Direction::kLowerBetter, base, worse, o);
  EXPECT_EQ(up.verdict, Verdict::kRegressed);
  EXPECT_NEAR(up.rel_change, 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(up.test.p_value, 2.0 / 252.0);
  EXPECT_GT(up.test.effect, 0.0);
  EXPECT_EQ(CompareSamples("acc", Direction::kHigherBetter, base, worse, o).verdict,
            Verdict::kImproved);
  EXPECT_EQ(CompareSamples("x", Direction::kUnknown, base, worse, o).verdict, Verdict::kChanged);
  EXPECT_EQ(CompareSamples("nmse", Direction::kLowerBetter, worse, base, o).verdict,
            Verdict::kImproved);
}

TEST(CompareTest, SignificantButSmallIsUnchanged) {
  // completely separated, but only 2 % apart: below the 5 % minimum effect
  const std::vector<double> base{1.0, 1.001, 1.002, 1.003, 1.004},
      next{1.02, 1.021, 1.022, 1.023, 1.024};
  const Comparison c = CompareSamples("nmse", Direction::kLowerBetter, base, next, {});
  EXPECT_LT(c.test.p_value, 0.05);
  EXPECT_EQ(c.verdict, Verdict::kUnchanged);
  EXPECT_EQ(CompareSamples("nmse", Direction::kLowerBetter, base, next, {0.05, 0.01}).verdict,
            Verdict::kRegressed);
}

TEST(CompareTest, ThreeSeedsPerSideAreInsufficientData) {
  const std::vector<double> base{1, 1.01, 1.02}, next{2, 2.01, 2.02};
  const Comparison c = CompareSamples("nmse", Direction::kLowerBetter, base, next, {});
  EXPECT_EQ(c.verdict, Verdict::kInsufficientData);
  EXPECT_DOUBLE_EQ(c.min_p, 0.1);
  EXPECT_NE(c.note.find("smallest attainable p is 0.1"), std::string::npos) << c.note;
  // at alpha 0.2 the same data is conclusive
  EXPECT_EQ(CompareSamples("nmse", Direction::kLowerBetter, base, next, {0.2, 0.05}).verdict,
            Verdict::kRegressed);
  EXPECT_EQ(CompareSamples("nmse", Direction::kLowerBetter, {}, next, {}).verdict,
            Verdict::kInsufficientData);
}

TEST(CompareTest, IdenticalDeterministicResultsAreIdentical) {
  const std::vector<double> v{0.1, 0.2, 0.3, 0.4, 0.5};
  const Comparison c = CompareSamples("nmse", Direction::kLowerBetter, v, v, {});
  EXPECT_EQ(c.verdict, Verdict::kIdentical);
  EXPECT_EQ(CompareSamples("nmse", Direction::kLowerBetter, v, v, {}, true).verdict,
            Verdict::kIdentical);
  EXPECT_EQ(c.rel_change, 0.0);
  EXPECT_DOUBLE_EQ(c.test.p_value, 1.0);
}

TEST(CompareTest, PlantedRegressionAndImprovementAreFoundNoiseIsNot) {
  // 8 groups x 5 seeds, 3 % noise; group 2's nmse is 40 % worse, group 5's context accuracy
  // 30 % better (higher)
  std::mt19937_64 rng(7);
  const ResultSet base = MakeSet(rng, 8, 5, 0.03, [](int, const char*) { return 1.0; });
  const ResultSet next = MakeSet(rng, 8, 5, 0.03, [](int g, const std::string& m) {
    if (g == 2 && m == "nmse") return 1.4;
    if (g == 5 && m == "context_accuracy") return 1.3;
    return 1.0;
  });
  const Report r = CompareResultSets(base, next, {});
  ASSERT_EQ(r.items.size(), 8u);
  const Comparison* reg = Find(r, "arm3 lwpr l2 0", "nmse");
  const Comparison* imp = Find(r, "arm3 lwpr l5 0", "context_accuracy");
  ASSERT_NE(reg, nullptr);
  ASSERT_NE(imp, nullptr);
  EXPECT_EQ(reg->verdict, Verdict::kRegressed);
  EXPECT_EQ(imp->verdict, Verdict::kImproved);
  EXPECT_EQ(r.regressed, 1);
  EXPECT_EQ(r.improved, 1);
  EXPECT_EQ(r.unchanged, 14);
  EXPECT_EQ(ExitCode(r), 1);
  EXPECT_EQ(r.geomean_n, 16);
  const std::string text = FormatText(r, false);
  EXPECT_NE(text.find("regressed  nmse"), std::string::npos) << text;
  EXPECT_NE(text.find("improved  context_accuracy"), std::string::npos) << text;
  // one regression and one improvement: mixed, which fails like a regression
  EXPECT_EQ(r.verdict, stats::SetVerdict::kMixed);
  EXPECT_EQ(text.rfind("verdict: mixed (1 regressed, 1 improved)\n", 0), 0u) << text;
  EXPECT_EQ(FormatMarkdown(r, false).rfind("## verdict: mixed", 0), 0u);
  EXPECT_EQ(ToJson(r).at("verdict"), "mixed");
}

TEST(CompareTest, PowerAndFalseAlarmRateOverRepeatedTrials) {
  // 2000 trials of 5 vs 5 seeds (the nightly sweep's count) at 10 % noise
  std::mt19937_64 rng(11);
  const CompareOptions o;
  const int trials = 2000;
  int false_alarms = 0, detected = 0;
  for (int t = 0; t < trials; ++t) {
    const Comparison noise = CompareSamples("nmse", Direction::kLowerBetter, Noisy(rng, 5, 1, 0.1),
                                            Noisy(rng, 5, 1, 0.1), o);
    false_alarms += stats::IsChange(noise.verdict);
    const Comparison planted = CompareSamples("nmse", Direction::kLowerBetter,
                                              Noisy(rng, 5, 1, 0.1), Noisy(rng, 5, 1.5, 0.1), o);
    detected += planted.verdict == Verdict::kRegressed;
  }
  const double rate = static_cast<double>(false_alarms) / trials;
  const double power = static_cast<double>(detected) / trials;
  std::printf("per-comparison false-alarm rate %.4f, power at +50 %% %.4f (%d trials)\n", rate,
              power, trials);
  RecordProperty("false_alarm_rate", std::to_string(rate));
  RecordProperty("power", std::to_string(power));
  // the exact test keeps the rate at or below alpha (binomial sd ~0.005 at 2000 trials)
  EXPECT_LE(rate, 0.05 + 0.015);
  EXPECT_GE(power, 0.9);
}

// the share of comparisons flagged and of runs that exit 1 over `trials` pairs of noise-only
// result sets of 24 groups x 2 metrics x 5 seeds with noise `cv`
std::pair<double, double> NoiseRates(double cv, int trials, std::uint64_t seed, int seeds = 5,
                                     CompareOptions options = {}) {
  std::mt19937_64 rng(seed);
  int runs_flagged = 0, comparisons = 0, flagged = 0;
  for (int t = 0; t < trials; ++t) {
    const ResultSet a = MakeSet(rng, 24, seeds, cv, [](int, const char*) { return 1.0; });
    const ResultSet b = MakeSet(rng, 24, seeds, cv, [](int, const char*) { return 1.0; });
    const Report r = CompareResultSets(a, b, options);
    runs_flagged += ExitCode(r);
    flagged += r.regressed + r.improved;
    comparisons +=
        r.regressed + r.improved + r.unchanged + r.insufficient + r.identical + r.inconclusive;
    EXPECT_EQ(ExitCode(r), r.regressed > 0 ? 1 : 0);
  }
  return {static_cast<double>(flagged) / comparisons, static_cast<double>(runs_flagged) / trials};
}

TEST(CompareTest, FalseAlarmRateOfWholeNoiseResultSets) {
  ADB_REPETITION_TEST("CompareTest.PlantedRegressionAndImprovementAreFoundNoiseIsNot");
  // noise well below the minimum effect (2 %): almost never a false alarm, per comparison or
  // per run of 48 comparisons; noise at twice the minimum effect (10 %): at most alpha per
  // comparison, but a run of 48 comparisons then often has one
  const int trials = 300;
  const auto [low_c, low_r] = NoiseRates(0.02, trials, 13);
  const auto [high_c, high_r] = NoiseRates(0.10, trials, 17);
  std::printf("noise 2 %%: %.4f of comparisons flagged, %.3f of runs exit 1 (%d trials)\n", low_c,
              low_r, trials);
  std::printf("noise 10 %%: %.4f of comparisons flagged, %.3f of runs exit 1 (%d trials)\n", high_c,
              high_r, trials);
  RecordProperty("noise2_run_exit1_rate", std::to_string(low_r));
  RecordProperty("noise10_per_comparison_rate", std::to_string(high_c));
  RecordProperty("noise10_run_exit1_rate", std::to_string(high_r));
  EXPECT_LE(low_c, 0.002);
  EXPECT_LE(low_r, 0.05);
  EXPECT_LE(high_c, 0.05 + 0.01);
}

TEST(CompareTest, FalseDiscoveryRateControlKeepsWholeRunsQuiet) {
  ADB_REPETITION_TEST("CompareTest.PlantedRegressionAndImprovementAreFoundNoiseIsNot");
  // 10 seeds per side at 10 % noise: per comparison ~alpha, so most runs of 48 comparisons flag
  // something; with the Benjamini–Hochberg adjustment few do, and a planted +40 % is still found
  CompareOptions fdr;
  fdr.fdr = true;
  const int trials = 200;
  const auto [plain_c, plain_r] = NoiseRates(0.10, trials, 19, 10);
  const auto [fdr_c, fdr_r] = NoiseRates(0.10, trials, 19, 10, fdr);
  std::printf("10 seeds, noise 10 %%: runs exit 1: %.3f plain, %.3f with --fdr (%d trials)\n",
              plain_r, fdr_r, trials);
  RecordProperty("fdr_run_exit1_rate", std::to_string(fdr_r));
  EXPECT_GT(plain_r, 0.3);
  EXPECT_LE(fdr_r, 0.05 + 0.03);
  std::mt19937_64 rng(23);
  const ResultSet base = MakeSet(rng, 24, 10, 0.1, [](int, const char*) { return 1.0; });
  const ResultSet next = MakeSet(rng, 24, 10, 0.1, [](int g, const std::string& m) {
    return g == 7 && m == "nmse" ? 1.4 : 1.0;
  });
  const Report r = CompareResultSets(base, next, fdr);
  const Comparison* c = Find(r, "arm3 lwpr l7 0", "nmse");
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->verdict, Verdict::kRegressed);
  EXPECT_LT(c->q_value, 0.05);
  EXPECT_GE(c->q_value, c->test.p_value);
}

TEST(CompareTest, StatusChangesAndMissingItemsAreReported) {
  std::mt19937_64 rng(3);
  ResultSet base = MakeSet(rng, 3, 5, 0.01, [](int, const char*) { return 1.0; });
  ResultSet next = base;
  // seed 2 of group 0 diverges in NEW; seed 4 of group 1 was failed in BASE and is ok now
  for (CellRecord& c : next.cells) {
    if (c.load == "l0" && c.seed == 2) {
      c.status = "diverged";
      c.error = "qdd not finite";
      c.scalars.clear();
    }
  }
  for (CellRecord& c : base.cells) {
    if (c.load == "l1" && c.seed == 4) {
      c.status = "failed";
      c.scalars.clear();
    }
  }
  // group 2 only in BASE, seed 5 of group 1 only in BASE, a new group only in NEW
  std::erase_if(next.cells, [](const CellRecord& c) {
    return c.load == "l2" || (c.load == "l1" && c.seed == 5);
  });
  CellRecord extra = next.cells.front();
  extra.load = "l9";
  next.cells.push_back(extra);
  const Report r = CompareResultSets(base, next, {});
  ASSERT_EQ(r.items.size(), 2u);
  ASSERT_EQ(r.items[0].status_changes.size(), 1u);
  EXPECT_EQ(r.items[0].status_changes[0].verdict, Verdict::kRegressed);
  EXPECT_EQ(r.items[0].status_changes[0].new_status, "diverged");
  ASSERT_EQ(r.items[1].status_changes.size(), 1u);
  EXPECT_EQ(r.items[1].status_changes[0].verdict, Verdict::kImproved);
  EXPECT_EQ(r.items[1].only_base, std::vector<std::string>{"seed 5"});
  EXPECT_EQ(r.only_base, std::vector<std::string>{"arm3 lwpr l2 0"});
  EXPECT_EQ(r.only_new, std::vector<std::string>{"arm3 lwpr l9 0"});
  EXPECT_EQ(ExitCode(r), 1);
  const std::string text = FormatText(r, false);
  EXPECT_NE(text.find("regressed  seed 2: ok -> diverged (qdd not finite)"), std::string::npos)
      << text;
  EXPECT_NE(text.find("missing in new: arm3 lwpr l2 0"), std::string::npos) << text;
  EXPECT_NE(text.find("missing in base: arm3 lwpr l9 0"), std::string::npos) << text;
  EXPECT_NE(text.find("missing in new: seed 5"), std::string::npos) << text;
  const nlohmann::json j = ToJson(r);
  // a divergence (regressed) and a repaired cell (improved): mixed
  EXPECT_EQ(j.at("verdict"), "mixed");
  EXPECT_FALSE(j.contains("overall"));
  EXPECT_FALSE(j.contains("regression"));
  EXPECT_EQ(j.at("only_base").size(), 1u);
}

// a deterministic result set: `groups` groups x `seeds` seeds, nmse spread over seeds, each cell
// with the configuration {"episode": {"iterations": iterations}, "seed": seed}
ResultSet DeterministicSet(int groups, int seeds, int iterations, double factor_group0 = 1.0) {
  ResultSet set;
  set.dir = "deterministic";
  for (int g = 0; g < groups; ++g) {
    for (int s = 1; s <= seeds; ++s) {
      CellRecord c = Proto();
      c.load = std::string("l").append(std::to_string(g));
      c.seed = static_cast<std::uint64_t>(s);
      c.config = {{"episode", {{"iterations", iterations}}}, {"seed", s}};
      const double v = 0.01 * (g + 1) * (1.0 + 0.7 * s);
      c.scalars = {{"nmse", g == 0 ? v * factor_group0 : v}, {"context_accuracy", 0.5 + 0.1 * s}};
      set.cells.push_back(c);
    }
  }
  return set;
}

TEST(CompareTest, DeterministicSweepsPairBySeed) {
  for (const int seeds : {2, 3}) {
    const ResultSet base = DeterministicSet(4, seeds, 10);
    // the same set: identical, exit 0
    const Report same = CompareResultSets(base, base, {});
    EXPECT_EQ(same.identical, 8);
    EXPECT_EQ(same.verdict, stats::SetVerdict::kIdentical);
    EXPECT_EQ(ExitCode(same), 0);
    EXPECT_NE(FormatText(same, false).find("8 identical"), std::string::npos);
    // x3 on group 0's nmse: a regression with 2 or 3 seeds, p 0, ratio 3
    const Report x3 = CompareResultSets(base, DeterministicSet(4, seeds, 10, 3.0), {});
    EXPECT_EQ(x3.regressed, 1);
    EXPECT_EQ(x3.identical, 7);
    EXPECT_EQ(ExitCode(x3), 1);
    const Comparison* c = Find(x3, "arm3 lwpr l0 0", "nmse");
    ASSERT_NE(c, nullptr);
    EXPECT_TRUE(c->paired);
    EXPECT_EQ(c->seeds.size(), static_cast<std::size_t>(seeds));
    EXPECT_EQ(c->p_value, 0.0);
    EXPECT_NEAR(c->ratio, 3.0, 1e-12);
    const std::string text = FormatText(x3, false);
    EXPECT_NE(text.find("regressed  nmse"), std::string::npos) << text;
    EXPECT_NE(text.find("ratio 3 [3, 3]"), std::string::npos) << text;
    const nlohmann::json j = ToJson(x3);
    EXPECT_EQ(j.at("counts").at("identical"), 7);
    EXPECT_EQ(j.at("items")[0].at("comparisons")[1].at("test"), "paired t (log ratio)");
  }
}

TEST(CompareTest, DifferentConfigurationsAreReportedNotCompared) {
  const Report r =
      CompareResultSets(DeterministicSet(3, 3, 10), DeterministicSet(3, 2, 2, 3.0), {});
  EXPECT_EQ(r.different_config.size(), 3u);
  EXPECT_EQ(r.regressed + r.identical + r.unchanged + r.insufficient, 0);
  ASSERT_EQ(r.items.size(), 3u);
  EXPECT_EQ(r.items[0].config_differences, std::vector<std::string>{"episode.iterations: 10 -> 2"});
  EXPECT_TRUE(r.items[0].comparisons.empty());
  EXPECT_EQ(ExitCode(r), 0);
  const std::string text = FormatText(r, false);
  EXPECT_NE(text.find("different configurations, not compared (3 groups: episode.iterations: 10 "
                      "-> 2)"),
            std::string::npos)
      << text;
  EXPECT_EQ(ToJson(r).at("different_config").size(), 3u);
  // nothing was compared: not comparable, exit 0 (1 only with --strict, compare_command.cc)
  EXPECT_EQ(r.verdict, stats::SetVerdict::kNotComparable);
  EXPECT_EQ(text.rfind("verdict: not comparable (every group in common ran a different "
                       "configuration)\n",
                       0),
            0u)
      << text;
  EXPECT_EQ(ToJson(r).at("verdict"), "not comparable");
}

// labels from sweep files reach neither the terminal nor a Markdown reader as escapes or links
TEST(CompareTest, LabelsAreEscapedInTextAndMarkdown) {
  std::mt19937_64 rng(11);
  const ResultSet base = MakeSet(rng, 6, 5, 0.02, [](int, const char*) { return 1.0; });
  ResultSet planted = base;
  for (CellRecord& c : planted.cells)
    if (c.load == "l3") c.scalars["nmse"] *= 1.3;
  ResultSet evil_base = base, evil_new = planted;
  for (ResultSet* set : {&evil_base, &evil_new}) {
    for (CellRecord& c : set->cells)
      if (c.load == "l3") c.load = "[x](javascript:alert(1))\x1b]0;T\a\x1b[2J";
  }
  const Report r = CompareResultSets(evil_base, evil_new, {});
  ASSERT_EQ(r.regressed, 1);
  const std::string text = FormatText(r, true), md = FormatMarkdown(r, true);
  EXPECT_EQ(text.find('\x1b'), std::string::npos) << text;
  EXPECT_EQ(md.find('\x1b'), std::string::npos) << md;
  EXPECT_EQ(text.find('\a'), std::string::npos) << text;
  EXPECT_NE(text.find("\\x1b]0;T\\x07\\x1b[2J"), std::string::npos) << text;
  EXPECT_EQ(md.find("[x](javascript"), std::string::npos) << md;
  EXPECT_NE(md.find("\\[x\\](javascript:alert(1))\\x1b\\]0;T\\x07\\x1b\\[2J"), std::string::npos)
      << md;
}

TEST(CompareTest, OneVerdictInTextMarkdownJsonAndExitCode) {
  std::mt19937_64 rng(11);
  const ResultSet base = MakeSet(rng, 6, 5, 0.02, [](int, const char*) { return 1.0; });
  // a 1.3x planted regression of one group's nmse (the rest the same cells): regression
  ResultSet planted = base;
  for (CellRecord& c : planted.cells)
    if (c.load == "l3") c.scalars["nmse"] *= 1.3;
  const Report r = CompareResultSets(base, planted, {});
  EXPECT_EQ(r.regressed, 1);
  EXPECT_EQ(r.verdict, stats::SetVerdict::kRegression);
  EXPECT_EQ(ExitCode(r), 1);
  const std::string text = FormatText(r, false), md = FormatMarkdown(r, false);
  EXPECT_EQ(text.rfind("verdict: regression (1 regressed, 0 improved)\n", 0), 0u) << text;
  EXPECT_EQ(md.rfind("## verdict: regression (1 regressed, 0 improved)\n", 0), 0u) << md;
  EXPECT_EQ(text.find("unchanged (geometric"), std::string::npos) << text;
  EXPECT_NE(text.find("geometric-mean cost ratio"), std::string::npos) << text;
  EXPECT_EQ(md.find("overall"), std::string::npos) << md;
  const nlohmann::json j = ToJson(r);
  EXPECT_EQ(j.at("verdict"), "regression");
  EXPECT_FALSE(j.contains("overall"));
  // the values shown are the means over the seeds, labelled so
  const Comparison* c = Find(r, "arm3 lwpr l3 0", "nmse");
  ASSERT_NE(c, nullptr);
  double mean = 0.0;
  for (const double v : c->next) mean += v / static_cast<double>(c->next.size());
  EXPECT_NEAR(c->new_mean, mean, 1e-15);
  EXPECT_NE(text.find("nmse mean "), std::string::npos) << text;
  char shown[64];
  std::snprintf(shown, sizeof shown, "-> %.4g", mean);
  EXPECT_NE(text.find(shown), std::string::npos) << shown << "\n" << text;
  EXPECT_NE(md.find("| base mean | new mean |"), std::string::npos) << md;
  EXPECT_EQ(j.at("items")[3].at("comparisons")[1].at("new_mean"), c->new_mean);
  // the set against itself: identical, exit 0
  const Report same = CompareResultSets(base, base, {});
  EXPECT_EQ(same.verdict, stats::SetVerdict::kIdentical);
  EXPECT_EQ(ExitCode(same), 0);
  EXPECT_EQ(FormatText(same, false).rfind("verdict: identical", 0), 0u);
  EXPECT_EQ(FormatMarkdown(same, false).rfind("## verdict: identical", 0), 0u);
  EXPECT_EQ(ToJson(same).at("verdict"), "identical");
  // the plant the other way: improvement, exit 0
  const Report better = CompareResultSets(planted, base, {});
  EXPECT_EQ(better.verdict, stats::SetVerdict::kImprovement);
  EXPECT_EQ(ExitCode(better), 0);
  EXPECT_EQ(FormatText(better, false).rfind("verdict: improvement", 0), 0u);
  // +2 % everywhere (significant, within the minimum effect): unchanged, exit 0
  ResultSet small = base;
  for (CellRecord& c2 : small.cells) c2.scalars["nmse"] *= 1.02;
  const Report unchanged = CompareResultSets(base, small, {});
  EXPECT_EQ(unchanged.verdict, stats::SetVerdict::kUnchanged);
  EXPECT_EQ(ExitCode(unchanged), 0);
  // no group in common: not comparable
  ResultSet other = base;
  for (CellRecord& c2 : other.cells) c2.robot = "iiwa14";
  const Report none = CompareResultSets(base, other, {});
  EXPECT_EQ(none.verdict, stats::SetVerdict::kNotComparable);
  EXPECT_EQ(ExitCode(none), 0);
  EXPECT_EQ(FormatText(none, false).rfind("verdict: not comparable (no group in common)", 0), 0u)
      << FormatText(none, false);
  EXPECT_EQ(ToJson(none).at("verdict"), "not comparable");
  const Report unread = NotComparable("results", "a", "b", {}, "a: /schema_version: 0");
  EXPECT_EQ(unread.verdict, stats::SetVerdict::kNotComparable);
  EXPECT_EQ(FormatText(unread, false).rfind("verdict: not comparable (a: /schema_version: 0)", 0),
            0u);
}

TEST(CompareTest, SeedsThatAreCopiesSayOneDistinctSeed) {
  // every seed of each side the same value (copies of one run): no "3 seeds paired", no p
  ResultSet base;
  base.dir = "copies";
  for (int s = 1; s <= 3; ++s) {
    CellRecord c = Proto();
    c.load = "static_1kg";
    c.seed = static_cast<std::uint64_t>(s);
    c.config = {{"episode", {{"iterations", 10}}}, {"seed", s}};
    c.scalars = {{"tracking_error", 0.0067}, {"nmse", 0.02}};
    base.cells.push_back(c);
  }
  ResultSet next = base;
  for (CellRecord& c : next.cells) c.scalars["tracking_error"] *= 1.3;
  const Report r = CompareResultSets(base, next, {});
  const Comparison* c = Find(r, "arm3 lwpr static_1kg 0", "tracking_error");
  ASSERT_NE(c, nullptr);
  EXPECT_TRUE(c->one_distinct);
  EXPECT_EQ(c->verdict, Verdict::kRegressed);
  EXPECT_TRUE(std::isnan(c->p_value));
  EXPECT_EQ(r.verdict, stats::SetVerdict::kRegression);
  const std::string text = FormatText(r, true);
  EXPECT_NE(text.find("1 distinct seed (3 copies per side)"), std::string::npos) << text;
  EXPECT_EQ(text.find("seeds paired"), std::string::npos) << text;
  EXPECT_EQ(text.find("p nan"), std::string::npos) << text;
  EXPECT_NE(text.find("no test"), std::string::npos) << text;
  EXPECT_NE(FormatMarkdown(r, true).find("1 distinct seed"), std::string::npos);
  const nlohmann::json j = ToJson(r).at("items")[0].at("comparisons");
  for (const nlohmann::json& cj : j) {
    EXPECT_TRUE(cj.at("p_value").is_null()) << cj.dump();
    EXPECT_EQ(cj.at("one_distinct"), true);
  }
  // the copies against themselves: identical
  const Report same = CompareResultSets(base, base, {});
  EXPECT_EQ(same.verdict, stats::SetVerdict::kIdentical);
  EXPECT_NE(FormatText(same, true).find("1 distinct seed"), std::string::npos);
}

TEST(CompareTest, ChangesBeyondTheMinimumEffectAreListedWithTheReason) {
  // 3 seeds that disagree: +22 % on average, p 0.074: inconclusive, listed without --all
  ResultSet base = DeterministicSet(1, 3, 10), next = base;
  const double logs[] = {0.1, 0.2, 0.3};
  for (std::size_t i = 0; i < next.cells.size(); ++i)
    next.cells[i].scalars["nmse"] *= std::exp(logs[i]);
  const Report r = CompareResultSets(base, next, {});
  EXPECT_EQ(r.inconclusive, 1);
  EXPECT_EQ(ExitCode(r), 0);
  const std::string text = FormatText(r, false);
  EXPECT_NE(text.find("inconclusive  nmse"), std::string::npos) << text;
  EXPECT_NE(text.find("the seeds disagree"), std::string::npos) << text;
  // gated on the effect alone, a regression
  CompareOptions effect;
  effect.fail_on_effect = true;
  const Report e = CompareResultSets(base, next, effect);
  EXPECT_EQ(e.regressed, 1);
  EXPECT_EQ(ExitCode(e), 1);
}

TEST(CompareTest, MarkdownEscapesLabels) {
  EXPECT_EQ(EscapeMarkdown("a|b <script>&\n"), "a\\|b &lt;script&gt;&amp; ");
  ResultSet base = DeterministicSet(1, 2, 10);
  for (CellRecord& c : base.cells) c.load = "a|b<i>x</i>";
  ResultSet next = base;
  for (CellRecord& c : next.cells) c.scalars["nmse"] *= 3.0;
  const std::string md = FormatMarkdown(CompareResultSets(base, next, {}), false);
  EXPECT_NE(md.find("| arm3 lwpr a\\|b&lt;i&gt;x&lt;/i&gt; 0 | nmse | regressed"),
            std::string::npos)
      << md;
  EXPECT_EQ(md.find("<i>"), std::string::npos) << md;
}

// The gate's false-alarm rate and power, measured: per seed a base value with a large seed
// effect (log-normal, sigma 0.5) and a new value = base x effect x log-normal run noise (sigma
// `noise`, the noise of the per-seed log ratio), tested paired as compare does for pairing
// seeds. Per comparison over `trials` draws; per run, the share of runs of 162 comparisons (the
// default sweep's count) with any change flagged.
struct GateRates {
  double false_alarm = 0.0, run_false_alarm = 0.0;
  double power_20 = 0.0, power_50 = 0.0, power_x3 = 0.0;
};
GateRates MeasureGate(int seeds, double noise, bool paired, std::uint64_t rng_seed,
                      const CompareOptions& options = {}) {
  std::mt19937_64 rng(rng_seed);
  std::normal_distribution<double> seed_effect(0.0, 0.5), run_noise(0.0, 1.0);
  auto draw = [&](double effect) {
    std::vector<double> base(seeds), next(seeds);
    for (int i = 0; i < seeds; ++i) {
      base[i] = std::exp(seed_effect(rng));
      next[i] = base[i] * effect * std::exp(noise * run_noise(rng));
    }
    return CompareSamples("nmse", Direction::kLowerBetter, base, next, options, paired);
  };
  // 4000 draws per rate in the unit test (its bounds hold at that size); the README's figures
  // are of ADB_GATE_TRIALS=20000
  const char* env = std::getenv("ADB_GATE_TRIALS");
  const int trials = env != nullptr ? std::max(100, std::atoi(env)) : 4000;
  const int runs = trials / 20, per_run = 162;
  GateRates g;
  int fa = 0, p20 = 0, p50 = 0, p3 = 0, run_fa = 0;
  for (int t = 0; t < trials; ++t) {
    fa += stats::IsChange(draw(1.0).verdict);
    p20 += draw(1.2).verdict == Verdict::kRegressed;
    p50 += draw(1.5).verdict == Verdict::kRegressed;
    p3 += draw(3.0).verdict == Verdict::kRegressed;
  }
  for (int r = 0; r < runs; ++r) {
    bool any = false;
    for (int c = 0; c < per_run; ++c) any = stats::IsChange(draw(1.0).verdict) || any;
    run_fa += any;
  }
  g.false_alarm = static_cast<double>(fa) / trials;
  g.run_false_alarm = static_cast<double>(run_fa) / runs;
  g.power_20 = static_cast<double>(p20) / trials;
  g.power_50 = static_cast<double>(p50) / trials;
  g.power_x3 = static_cast<double>(p3) / trials;
  return g;
}

TEST(GateSimulationTest, FalseAlarmRateAndPowerOfThePairedGate) {
  ADB_REPETITION_TEST("CompareTest.PowerAndFalseAlarmRateOverRepeatedTrials");
  std::printf("test     seeds noise  false alarm  per run of 162  power +20%%  +50%%    x3\n");
  for (const double noise : {0.0, 0.02, 0.10}) {
    for (const int seeds : {2, 3, 5}) {
      const GateRates g = MeasureGate(seeds, noise, true, 100 + seeds);
      std::printf("paired   %d     %4.0f%%  %.4f       %.3f           %.3f     %.3f  %.3f\n", seeds,
                  100 * noise, g.false_alarm, g.run_false_alarm, g.power_20, g.power_50,
                  g.power_x3);
      RecordProperty("paired_" + std::to_string(seeds) + "_" + std::to_string(noise),
                     std::to_string(g.false_alarm) + " " + std::to_string(g.run_false_alarm) + " " +
                         std::to_string(g.power_20) + " " + std::to_string(g.power_50) + " " +
                         std::to_string(g.power_x3));
      // at most alpha per comparison (binomial sd 0.0015 at 20,000 trials)
      EXPECT_LE(g.false_alarm, 0.05 + 0.005);
      if (noise == 0.0) {
        // deterministic: no false alarm at all, every change beyond min effect found
        EXPECT_EQ(g.false_alarm, 0.0);
        EXPECT_EQ(g.power_20, 1.0);
        EXPECT_EQ(g.power_x3, 1.0);
      }
      if (noise == 0.02) {
        EXPECT_GE(g.power_x3, 0.99);
      }
      if (seeds == 5) {
        EXPECT_GE(g.power_50, 0.95);
      }
    }
  }
  // the unpaired U test on the same data, for contrast: it cannot flag anything with 2 or 3
  // seeds, and the seed effect hides most changes at 5
  for (const int seeds : {2, 3, 5}) {
    const GateRates g = MeasureGate(seeds, 0.10, false, 200 + seeds);
    std::printf("U test   %d     %4.0f%%  %.4f       %.3f           %.3f     %.3f  %.3f\n", seeds,
                10.0, g.false_alarm, g.run_false_alarm, g.power_20, g.power_50, g.power_x3);
    if (seeds < 5) {
      EXPECT_EQ(g.power_x3, 0.0);
    }
  }
  // gating on effect size alone on noisy data: every noise excursion beyond min effect counts
  CompareOptions fail;
  fail.fail_on_effect = true;
  const GateRates e = MeasureGate(3, 0.02, true, 300, fail);
  std::printf("--fail-on-effect, 3 seeds, 2 %% noise: false alarm %.4f, per run %.3f\n",
              e.false_alarm, e.run_false_alarm);
}

class CompareFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("adb_compare_test_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "cells");
    Write(dir_ / "summary.json", R"({"schema_version": 3, "groups": []})");
  }
  void TearDown() override { fs::remove_all(dir_); }
  static void Write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }
  // a valid cell document but for `labels` and `rest` (status, error, metrics)
  static std::string Cell(const std::string& labels, const std::string& rest) {
    return R"({"schema_version": 3, "id": "0123456789abcdef", "labels": )" + labels +
           R"(, "seed": 1, "error": null, "series": {}, "timing": {},
              "config": {"robot": {}, "method": {}, "load": {}, "noise": {}, "episode": {}},
              "meta": {"adaptbench_version": "0", "compiler": "c", "cxx_flags": "",
                       "build_type": "Release", "start_time": "2026-01-01T00:00:00Z",
                       "git": {}, "host": null, "duration_s": 0}, )" +
           rest + "}";
  }
  // the message of the ConfigError LoadResultSet throws
  std::string LoadError() {
    try {
      LoadResultSet(dir_);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "no error";
  }
  fs::path dir_;
};

const char* kLabels = R"({"robot": "arm3", "method": "pd", "load": "none", "noise": "0"})";

TEST_F(CompareFilesTest, LoadsACell) {
  Write(dir_ / "cells/0123456789abcdef.json",
        Cell(kLabels,
             R"("status": "ok", "metrics": {"summary": {"nmse": null, "tracking_error": 0.5}})"));
  const ResultSet s = LoadResultSet(dir_);
  ASSERT_EQ(s.cells.size(), 1u);
  EXPECT_EQ(s.cells[0].scalars.size(), 1u);
  EXPECT_EQ(s.cells[0].scalars.at("tracking_error"), 0.5);
}

TEST_F(CompareFilesTest, BadCellsNameTheFileAndField) {
  const std::string cell = "cells/0123456789abcdef.json";
  Write(dir_ / cell, "{\"id\": ");
  EXPECT_NE(LoadError().find("0123456789abcdef.json: malformed JSON"), std::string::npos)
      << LoadError();
  Write(dir_ / cell, Cell(R"({"robot": "arm3", "method": "pd", "load": "none"})",
                          R"("status": "ok", "metrics": {"summary": {}})"));
  EXPECT_NE(LoadError().find("0123456789abcdef.json: /labels/noise: missing"), std::string::npos)
      << LoadError();
  Write(dir_ / cell, Cell(kLabels, R"("status": "done", "metrics": {"summary": {}})"));
  EXPECT_NE(LoadError().find("0123456789abcdef.json: /status: must be one of \"ok\", "
                             "\"diverged\", \"failed\""),
            std::string::npos)
      << LoadError();
  Write(dir_ / cell, Cell(kLabels, R"("status": "ok", "metrics": {"summary": {"nmse": "x"}})"));
  EXPECT_NE(LoadError().find("0123456789abcdef.json: /metrics/summary/nmse: must be a number or "
                             "null"),
            std::string::npos)
      << LoadError();
  Write(dir_ / cell, Cell(kLabels, R"("status": "ok", "metrics": {})"));
  EXPECT_NE(LoadError().find("0123456789abcdef.json: /metrics/summary: missing"), std::string::npos)
      << LoadError();
  // another schema version: the message every reader gives
  std::string v99 = Cell(kLabels, R"("status": "ok", "metrics": {"summary": {}})");
  v99.replace(v99.find("\"schema_version\": 3"), 19, "\"schema_version\": 99");
  Write(dir_ / cell, v99);
  EXPECT_NE(LoadError().find("0123456789abcdef.json: /schema_version: 99 is not supported (this "
                             "adaptbench reads version 3)"),
            std::string::npos)
      << LoadError();
  fs::remove(dir_ / "summary.json");
  EXPECT_NE(LoadError().find("summary.json"), std::string::npos) << LoadError();
  Write(dir_ / "summary.json", R"({"schema_version": 3, "groups": []})");
  fs::remove_all(dir_ / "cells");
  EXPECT_NE(LoadError().find("cells: missing"), std::string::npos) << LoadError();
  fs::remove_all(dir_);
  EXPECT_NE(LoadError().find("no such result directory"), std::string::npos) << LoadError();
}

TEST_F(CompareFilesTest, BenchmarkFilesSkipAggregatesAndConvertUnits) {
  const std::string entries =
      R"({"name": "BM_A/repeats:3", "run_name": "BM_A", "run_type": "iteration", "real_time": 1.0,
          "cpu_time": 1.5, "time_unit": "us", "items_per_second": 1000.0, "iterations": 10},
         {"name": "BM_A/repeats:3", "run_name": "BM_A", "run_type": "iteration", "real_time": 2.0,
          "cpu_time": 2.5, "time_unit": "us", "items_per_second": 900.0, "iterations": 10},
         {"name": "BM_A_mean", "run_name": "BM_A", "run_type": "aggregate", "real_time": 1.5,
          "cpu_time": 2.0, "time_unit": "us", "aggregate_name": "mean"},
         {"name": "BM_B", "run_name": "BM_B", "run_type": "iteration", "real_time": 3.0,
          "cpu_time": 3.0, "time_unit": "ms", "error_occurred": true, "error_message": "boom"})";
  Write(dir_ / "b.json", R"({"context": {"commit": "abc"}, "benchmarks": [)" + entries + "]}");
  const BenchSet s = LoadBenchSet(dir_ / "b.json");
  ASSERT_EQ(s.benchmarks.size(), 2u);
  EXPECT_EQ(s.benchmarks[0].repetitions, 2);
  EXPECT_EQ(s.benchmarks[0].values.at("real_time"), (std::vector<double>{1000.0, 2000.0}));
  EXPECT_EQ(s.benchmarks[0].values.at("items_per_second"), (std::vector<double>{1000.0, 900.0}));
  EXPECT_EQ(s.benchmarks[1].error, "boom");
  Write(
      dir_ / "c.json",
      R"({"benchmarks": [{"name": "BM_A", "real_time": 1, "cpu_time": 1, "time_unit": "fortnight"}]})");
  try {
    LoadBenchSet(dir_ / "c.json");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("c.json: benchmarks[0].time_unit"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(ParseCounterSpec("items_per_second").direction, Direction::kHigherBetter);
  EXPECT_EQ(ParseCounterSpec("fields").direction, Direction::kLowerBetter);
  EXPECT_EQ(ParseCounterSpec("fields:higher").direction, Direction::kHigherBetter);
  EXPECT_THROW(ParseCounterSpec("fields:up"), ConfigError);
}

}  // namespace
}  // namespace adb::compare
