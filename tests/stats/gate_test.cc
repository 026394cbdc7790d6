// Tests for stats/gate.cc: the regression gate's verdicts (paired by seed and unpaired), the
// paired t test against a hand computation, the pairing by seed and the configuration check,
// the minimum effect's exact boundary, seeds that are copies (1 distinct seed) and the one
// verdict of a whole comparison.
// (Built into compare_test, tests/compare/CMakeLists.txt.)

#include "stats/gate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace adb::stats {
namespace {

constexpr Direction kLower = Direction::kLowerBetter;

TEST(GateTest, DeterministicTripleIsAConsistentRegressionWithTwoAndThreeSeeds) {
  for (const std::vector<double>& base :
       {std::vector<double>{1e-4, 3e-4}, std::vector<double>{1e-4, 3e-4, 2e-5}}) {
    std::vector<double> next;
    for (const double v : base) next.push_back(3.0 * v);
    const Decision d = Decide(base, next, true, kLower, {});
    EXPECT_EQ(d.verdict, Verdict::kRegressed);
    EXPECT_TRUE(d.paired);
    EXPECT_EQ(d.test, "paired t (log ratio)");
    EXPECT_EQ(d.p_value, 0.0);
    EXPECT_EQ(d.paired_test.sd, 0.0);
    EXPECT_NEAR(d.ratio, 3.0, 1e-12);
    EXPECT_NEAR(d.ratio_lo, 3.0, 1e-12);
    EXPECT_NEAR(d.ratio_hi, 3.0, 1e-12);
    EXPECT_NEAR(d.rel_change, 2.0, 1e-12);
    EXPECT_EQ(d.note, "the same ratio on every seed");
    // the other way round, an improvement; for an accuracy, the other way again
    EXPECT_EQ(Decide(next, base, true, kLower, {}).verdict, Verdict::kImproved);
    EXPECT_EQ(Decide(base, next, true, Direction::kHigherBetter, {}).verdict, Verdict::kImproved);
    EXPECT_EQ(Decide(base, next, true, Direction::kUnknown, {}).verdict, Verdict::kChanged);
    // unpaired, the same values cannot reach alpha 0.05 with 2 or 3 per side
    const Decision u = Decide(base, next, false, kLower, {});
    EXPECT_EQ(u.verdict, Verdict::kInsufficientData);
    EXPECT_NE(u.note.find("smallest attainable p"), std::string::npos) << u.note;
  }
}

TEST(GateTest, IdenticalValuesAreIdentical) {
  const std::vector<double> v{0.1, 0.2, 0.3};
  EXPECT_EQ(Decide(v, v, true, kLower, {}).verdict, Verdict::kIdentical);
  EXPECT_EQ(Decide(v, std::vector<double>{0.3, 0.1, 0.2}, false, kLower, {}).verdict,
            Verdict::kIdentical);
  const Decision one = Decide(std::vector<double>{2.0}, std::vector<double>{2.0}, true, kLower, {});
  EXPECT_EQ(one.verdict, Verdict::kIdentical);
  EXPECT_EQ(one.rel_change, 0.0);
}

TEST(GateTest, PairedTTestMatchesAHandComputation) {
  // log ratios 0.1, 0.2, 0.3: mean 0.2, sd 0.1, t = 0.2 / (0.1 / sqrt 3), df 2, where
  // P(|T| > t) = 1 - t / sqrt(2 + t^2)
  const std::vector<double> base{1.0, 2.0, 4.0};
  const std::vector<double> next{std::exp(0.1), 2.0 * std::exp(0.2), 4.0 * std::exp(0.3)};
  const PairedTest t = PairedTTest(base, next, 0.05);
  EXPECT_TRUE(t.log_ratio);
  EXPECT_NEAR(t.mean, 0.2, 1e-12);
  EXPECT_NEAR(t.sd, 0.1, 1e-12);
  const double tt = 0.2 / (0.1 / std::sqrt(3.0));
  EXPECT_NEAR(t.t, tt, 1e-10);
  EXPECT_NEAR(t.p_value, 1.0 - tt / std::sqrt(2.0 + tt * tt), 1e-12);
  EXPECT_NEAR(t.ci_hi - t.mean, 4.302652729749464 * 0.1 / std::sqrt(3.0), 1e-10);
  // p 0.074 > alpha: a +22 % change the seeds do not agree on is inconclusive, with the reason
  const Decision d = Decide(base, next, true, kLower, {});
  EXPECT_EQ(d.verdict, Verdict::kInconclusive);
  EXPECT_TRUE(d.beyond_min_effect);
  EXPECT_NE(d.note.find("the seeds disagree"), std::string::npos) << d.note;
  EXPECT_NEAR(d.ratio, std::exp(0.2), 1e-12);
  EXPECT_LT(d.ratio_lo, 1.0);
  // gating on the effect alone makes it a regression; alpha 0.1 a significant one
  GateOptions effect;
  effect.fail_on_effect = true;
  const Decision e = Decide(base, next, true, kLower, effect);
  EXPECT_EQ(e.verdict, Verdict::kRegressed);
  EXPECT_NE(e.note.find("--fail-on-effect"), std::string::npos) << e.note;
  EXPECT_EQ(Decide(base, next, true, kLower, {0.1, 0.05, false}).verdict, Verdict::kRegressed);
  EXPECT_THROW(PairedTTest(base, std::vector<double>{1.0}, 0.05), std::invalid_argument);
}

TEST(GateTest, SmallChangesAreUnchangedWhateverTheTest) {
  // a consistent +2 %: significant (p 0) but within the 5 % minimum effect
  const std::vector<double> base{1.0, 2.0}, next{1.02, 2.04};
  const Decision d = Decide(base, next, true, kLower, {});
  EXPECT_EQ(d.verdict, Verdict::kUnchanged);
  EXPECT_FALSE(d.beyond_min_effect);
  EXPECT_EQ(Decide(base, next, true, kLower, {0.05, 0.01, false}).verdict, Verdict::kRegressed);
  // unpaired 2 vs 2 within the minimum effect: unchanged, not insufficient data
  EXPECT_EQ(Decide(base, next, false, kLower, {}).verdict, Verdict::kUnchanged);
}

TEST(GateTest, OnePairAndNonPositiveValues) {
  const Decision one = Decide(std::vector<double>{1.0}, std::vector<double>{3.0}, true, kLower, {});
  EXPECT_EQ(one.verdict, Verdict::kInsufficientData);
  EXPECT_NE(one.note.find("1 pair"), std::string::npos) << one.note;
  GateOptions effect;
  effect.fail_on_effect = true;
  EXPECT_EQ(
      Decide(std::vector<double>{1.0}, std::vector<double>{3.0}, true, kLower, effect).verdict,
      Verdict::kRegressed);
  // a zero among the values: differences instead of log ratios
  const Decision diff =
      Decide(std::vector<double>{0.0, 1.0}, std::vector<double>{1.0, 2.0}, true, kLower, {});
  EXPECT_EQ(diff.test, "paired t (difference)");
  EXPECT_EQ(diff.verdict, Verdict::kRegressed);
  EXPECT_NEAR(diff.rel_change, 2.0, 1e-12);  // mean difference 1 over mean base 0.5
  EXPECT_EQ(Decide(std::vector<double>{}, std::vector<double>{1.0}, false, kLower, {}).verdict,
            Verdict::kInsufficientData);
  EXPECT_THROW(Decide(std::vector<double>{1.0, 2.0}, std::vector<double>{1.0}, true, kLower, {}),
               std::invalid_argument);
  EXPECT_THROW(
      Decide(std::vector<double>{std::nan("")}, std::vector<double>{1.0}, false, kLower, {}),
      std::invalid_argument);
}

TEST(GateTest, DecideBySeedPairsTheCommonSeedsOfTheSameConfiguration) {
  const std::map<std::uint64_t, double> base{{1, 1.0}, {2, 2.0}, {3, 4.0}};
  const std::map<std::uint64_t, double> next{{2, 6.0}, {3, 12.0}, {4, 1.0}};
  const SeedDecision paired = DecideBySeed(base, next, true, kLower, {});
  EXPECT_EQ(paired.seeds, (std::vector<std::uint64_t>{2, 3}));
  EXPECT_EQ(paired.base, (std::vector<double>{2.0, 4.0}));
  EXPECT_EQ(paired.decision.verdict, Verdict::kRegressed);
  const SeedDecision unpaired = DecideBySeed(base, next, false, kLower, {});
  EXPECT_TRUE(unpaired.seeds.empty());
  EXPECT_FALSE(unpaired.decision.paired);
  EXPECT_EQ(unpaired.base.size(), 3u);
  EXPECT_EQ(unpaired.decision.test, "Mann-Whitney U");
  // no common seed: unpaired even for the same configuration
  EXPECT_FALSE(DecideBySeed({{1, 1.0}}, {{2, 1.0}}, true, kLower, {}).decision.paired);
}

TEST(GateTest, ConfigDifferencesNameThePathsAndIgnoreTheSeed) {
  const nlohmann::json a = {{"seed", 1},
                            {"episode", {{"iterations", 10}, {"dt", 0.001}}},
                            {"robot", {{"urdf_xml", std::string(200, 'x')}}},
                            {"method", {{"params", nlohmann::json::object()}}}};
  nlohmann::json b = a;
  b["seed"] = 2;
  EXPECT_TRUE(ConfigDifferences(a, b).empty());
  b["episode"]["iterations"] = 2;
  b["robot"]["urdf_xml"] = std::string(200, 'y');
  b["method"]["params"]["k"] = 3;
  const std::vector<std::string> d = ConfigDifferences(a, b);
  ASSERT_EQ(d.size(), 3u);
  EXPECT_EQ(d[0], "episode.iterations: 10 -> 2");
  EXPECT_EQ(d[1], "method.params.k: missing -> 3");
  EXPECT_EQ(d[2], "robot.urdf_xml: differs");
  EXPECT_TRUE(ConfigDifferences(nullptr, nullptr).empty());
}

TEST(GateTest, AChangeOfExactlyTheMinimumEffectCounts) {
  // the boundary itself, a rounding below it, and clearly below it
  EXPECT_TRUE(AtLeastMinEffect(0.1, 0.1));
  EXPECT_TRUE(AtLeastMinEffect(-0.1, 0.1));
  EXPECT_TRUE(AtLeastMinEffect(std::nextafter(0.1, 0.0), 0.1));
  EXPECT_TRUE(AtLeastMinEffect(0.1 * (1.0 - 1e-12), 0.1));
  EXPECT_FALSE(AtLeastMinEffect(0.1 * (1.0 - 1e-6), 0.1));
  EXPECT_FALSE(AtLeastMinEffect(0.0999, 0.1));
  EXPECT_FALSE(AtLeastMinEffect(0.0, 0.0));  // no change never counts, even with min effect 0
  EXPECT_TRUE(AtLeastMinEffect(1e-300, 0.0));
  EXPECT_FALSE(AtLeastMinEffect(std::nan(""), 0.1));
  // ratio exactly 1.1 on every seed with --min-effect 0.1: paired (through logarithms, p 0),
  // unpaired (medians) and one distinct seed all count it; 0.1 + 1e-6 does not
  const std::vector<double> base{1.0, 2.0, 4.0, 8.0, 16.0};
  std::vector<double> next;
  for (const double v : base) next.push_back(1.1 * v);
  const std::vector<double> copies{3.0, 3.0, 3.0}, copies_next{3.3, 3.3, 3.3};
  const GateOptions at{0.05, 0.1, false}, above{0.05, 0.1 + 1e-6, false};
  for (const bool paired : {true, false}) {
    const Decision d = Decide(base, next, paired, kLower, at);
    EXPECT_TRUE(d.beyond_min_effect) << paired << " " << d.rel_change;
    // unpaired, the overlapping samples cannot be confirmed: listed as inconclusive, not unchanged
    EXPECT_EQ(d.verdict, paired ? Verdict::kRegressed : Verdict::kInconclusive) << d.note;
    EXPECT_EQ(Decide(base, next, paired, kLower, above).verdict, Verdict::kUnchanged);
    EXPECT_FALSE(Decide(base, next, paired, kLower, above).beyond_min_effect);
    const Decision c = Decide(copies, copies_next, paired, kLower, at);
    EXPECT_TRUE(c.one_distinct);
    EXPECT_EQ(c.verdict, Verdict::kRegressed);
    EXPECT_EQ(Decide(copies, copies_next, paired, kLower, above).verdict, Verdict::kUnchanged);
    // down by exactly 10 %: an improvement of exactly the minimum effect
    std::vector<double> down;
    for (const double v : base) down.push_back(0.9 * v);
    EXPECT_EQ(Decide(base, down, paired, kLower, at).verdict,
              paired ? Verdict::kImproved : Verdict::kInconclusive);
  }
}

TEST(GateTest, SeedsThatAreCopiesAreOneDistinctSeedDecidedWithoutATest) {
  const std::vector<double> base{0.01, 0.01, 0.01};
  const std::vector<double> same{0.01, 0.01, 0.01};
  const std::vector<double> worse{0.013, 0.013, 0.013}, slightly{0.0102, 0.0102, 0.0102};
  // equal copies: identical, no p-value claimed
  const Decision id = Decide(base, same, true, kLower, {});
  EXPECT_EQ(id.verdict, Verdict::kIdentical);
  EXPECT_TRUE(id.one_distinct);
  EXPECT_TRUE(std::isnan(id.p_value));
  EXPECT_EQ(id.test, "deterministic (1 distinct seed)");
  // x1.3 on the copies: a deterministic regression by min-effect alone, labelled so
  const Decision d = Decide(base, worse, true, kLower, {});
  EXPECT_TRUE(d.one_distinct);
  EXPECT_EQ(d.base_distinct, 1);
  EXPECT_EQ(d.new_distinct, 1);
  EXPECT_EQ(d.verdict, Verdict::kRegressed);
  EXPECT_EQ(d.test, "deterministic (1 distinct seed)");
  EXPECT_TRUE(std::isnan(d.p_value));
  EXPECT_TRUE(std::isnan(d.min_p));
  EXPECT_TRUE(std::isnan(d.ratio_lo));  // no interval from one run
  EXPECT_NEAR(d.ratio, 1.3, 1e-12);
  EXPECT_NEAR(d.rel_change, 0.3, 1e-12);
  EXPECT_EQ(d.note, "a deterministic change, by min-effect alone");
  EXPECT_EQ(Decide(worse, base, true, kLower, {}).verdict, Verdict::kImproved);
  // the same unpaired (otherwise 3 vs 3 cannot reach alpha: insufficient data)
  EXPECT_EQ(Decide(base, worse, false, kLower, {}).verdict, Verdict::kRegressed);
  // +2 % on the copies: within the minimum effect, unchanged
  const Decision small = Decide(base, slightly, true, kLower, {});
  EXPECT_TRUE(small.one_distinct);
  EXPECT_EQ(small.verdict, Verdict::kUnchanged);
  // one side of copies, the other spread: a sample, tested as usual, its copies counted
  const Decision half = Decide(base, std::vector<double>{0.013, 0.0131, 0.0129}, true, kLower, {});
  EXPECT_FALSE(half.one_distinct);
  EXPECT_EQ(half.base_distinct, 1);
  EXPECT_EQ(half.new_distinct, 3);
  EXPECT_EQ(half.test, "paired t (log ratio)");
  EXPECT_FALSE(std::isnan(half.p_value));
  // one seed per side is one pair (insufficient data), not "1 distinct seed" of copies
  const Decision one =
      Decide(std::vector<double>{0.01}, std::vector<double>{0.013}, true, kLower, {});
  EXPECT_FALSE(one.one_distinct);
  EXPECT_EQ(one.verdict, Verdict::kInsufficientData);
}

TEST(GateTest, OneVerdictOfAWholeComparison) {
  Tally t;
  EXPECT_EQ(DecideSet(t), SetVerdict::kNotComparable);
  t.Add(Verdict::kIdentical);
  EXPECT_EQ(DecideSet(t), SetVerdict::kIdentical);
  t.Add(Verdict::kUnchanged);
  EXPECT_EQ(DecideSet(t), SetVerdict::kUnchanged);
  t.Add(Verdict::kInconclusive);
  t.Add(Verdict::kInsufficientData);
  t.Add(Verdict::kChanged);
  EXPECT_EQ(DecideSet(t), SetVerdict::kUnchanged);
  Tally r = t, i = t;
  r.Add(Verdict::kRegressed);
  EXPECT_EQ(DecideSet(r), SetVerdict::kRegression);
  i.Add(Verdict::kImproved);
  EXPECT_EQ(DecideSet(i), SetVerdict::kImprovement);
  r.Add(Verdict::kImproved);
  EXPECT_EQ(DecideSet(r), SetVerdict::kMixed);
  EXPECT_EQ(r.Total(), 7);
  EXPECT_TRUE(SetVerdictFails(SetVerdict::kRegression));
  EXPECT_TRUE(SetVerdictFails(SetVerdict::kMixed));
  for (const SetVerdict v : {SetVerdict::kImprovement, SetVerdict::kUnchanged,
                             SetVerdict::kIdentical, SetVerdict::kNotComparable})
    EXPECT_FALSE(SetVerdictFails(v)) << SetVerdictName(v);
  EXPECT_STREQ(SetVerdictName(SetVerdict::kNotComparable), "not comparable");
  EXPECT_STREQ(SetVerdictName(SetVerdict::kMixed), "mixed");
}

TEST(GateTest, VerdictNames) {
  EXPECT_STREQ(VerdictName(Verdict::kIdentical), "identical");
  EXPECT_STREQ(VerdictName(Verdict::kInconclusive), "inconclusive");
  EXPECT_STREQ(VerdictName(Verdict::kInsufficientData), "insufficient data");
  EXPECT_TRUE(IsChange(Verdict::kChanged));
  EXPECT_FALSE(IsChange(Verdict::kInconclusive));
}

}  // namespace
}  // namespace adb::stats
