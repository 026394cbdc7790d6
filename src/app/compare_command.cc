// `adaptbench compare`: two result sets, or two Google Benchmark JSON files, with a statistical
// gate (compare/compare.h).

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "app/commands.h"
#include "common/args.h"
#include "common/config_error.h"
#include "common/json_io.h"
#include "compare/compare.h"

namespace adb::app {
namespace {

void PrintHelp() {
  std::printf(
      "usage: adaptbench compare BASE NEW [--alpha 0.05] [--min-effect 0.05]\n"
      "                          [--format text|markdown|json] [--all] [--strict] [--fdr]\n"
      "                          [--fail-on-effect] [--out FILE]\n"
      "       adaptbench compare --bench BASE.json NEW.json [--counter NAME[:higher|:lower]]...\n\n"
      "Compares two result directories of 'adaptbench run' (or 'adaptbench merge'): for every\n"
      "(robot, method, load, noise) group and summary metric, the seeds' values of NEW against\n"
      "BASE, and prints one verdict first: regression, improvement, mixed (some metrics\n"
      "regressed, others improved), unchanged, identical, or not comparable (no group in\n"
      "common, every common group of different configurations, an empty side, or a result set\n"
      "of another schema version).\n\n"
      "Cells of the same configuration pair by seed (deterministic simulation): a paired\n"
      "Student t test (n - 1 degrees of freedom) of the per-seed log ratios ln(new/base)\n"
      "(differences new - base when a value is <= 0); the change is the geometric-mean ratio\n"
      "exp(mean) - 1, shown with its (1 - alpha) confidence interval. The same ratio on every\n"
      "seed (e.g. x3) is a consistent change: p = 0. One pair cannot be tested (insufficient\n"
      "data). Values that do not pair get a two-sided Mann-Whitney U test and the change of the\n"
      "medians. When every seed of each side has the same value (the seeds are copies of one\n"
      "run, e.g. noise 0 without variation) the gate reports '1 distinct seed' and runs no\n"
      "test: equal values are identical, a change is judged by min-effect alone.\n\n"
      "A metric regressed or improved when the change is at least min-effect (relative; a\n"
      "change of exactly min-effect counts) and p < alpha; which way is better is the metric\n"
      "registry's (lower for nmse, feedback_ratio, tracking_error, task_space_error,\n"
      "adaptation_time, settling_time and switch_error_ratio; higher for adaptation_recovered\n"
      "and the context and separation accuracies; a cell's adaptation_time is the mean over its\n"
      "recovered switches, so a switch that stops recovering shows in adaptation_recovered).\n"
      "Equal values on every seed are 'identical'; a change\n"
      "of at least min-effect the test cannot confirm is listed as 'inconclusive' or\n"
      "'insufficient data' (too few values for p < alpha: 3 unpaired seeds per side give at\n"
      "best p = 0.1) with the reason. Groups whose cells ran different configurations\n"
      "(iterations, episode, robot, load, method parameters) are listed with the differences\n"
      "and not compared. A cell finished in BASE that diverged or failed in NEW is a\n"
      "regression. Groups, seeds and metrics on one side only are listed. The base and new\n"
      "values shown are means over the seeds, as in the summary tables. The geometric mean of\n"
      "the cost ratios (new/base, or base/new when higher is better) is printed as a figure;\n"
      "it does not decide the verdict.\n\n"
      "With --bench, BASE and NEW are Google Benchmark JSON files (--benchmark_format=json\n"
      "--benchmark_repetitions=N): per benchmark, the repetitions' real_time and cpu_time, and\n"
      "every --counter (rates, *_per_second, are higher-better unless :lower is given).\n\n"
      "options:\n"
      "  --alpha A        significance level of the two-sided test (default 0.05)\n"
      "  --min-effect E   smallest relative change that counts (default 0.05; a change of\n"
      "                   exactly E counts)\n"
      "  --format F       text (default), markdown or json\n"
      "  --all            list every comparison, not only the conclusive ones\n"
      "  --strict         items (groups, seeds, benchmarks) missing in NEW, and groups of\n"
      "                   different configurations, count as regressions\n"
      "  --fdr            control the false-discovery rate over all comparisons (Benjamini-\n"
      "                   Hochberg): a change counts when its adjusted p is below alpha\n"
      "  --fail-on-effect gate on effect size alone: every change of at least min-effect "
      "regresses\n"
      "                   or improves whatever p is (for deterministic sweeps)\n"
      "  --out FILE       also write the report in --format to FILE (atomically)\n\n"
      "exit status: 0 for improvement, unchanged, identical and not comparable (1 with\n"
      "--strict when items are missing in NEW or of different configurations), 1 for\n"
      "regression and mixed, 2 bad input (also a result set of another schema version: the\n"
      "verdict is then 'not comparable').\n");
}

std::string Format(const compare::Report& report, const std::string& format, bool all) {
  if (format == "json") return compare::ToJson(report).dump(1) + "\n";
  if (format == "markdown") return compare::FormatMarkdown(report, all);
  return compare::FormatText(report, all);
}

}  // namespace

int RunCompareCommand(Args args) {
  compare::CompareOptions options;
  std::string format = "text", out_file;
  bool bench = false, all = false, strict = false;
  std::vector<compare::CounterSpec> counters;
  std::vector<std::string> inputs;
  ArgReader a(args, "compare");
  while (a.Next()) {
    if (a.Is("--help", "-h")) {
      PrintHelp();
      return 0;
    } else if (a.Is("--alpha")) {
      options.alpha = a.Number();
    } else if (a.Is("--min-effect")) {
      options.min_effect = a.Number();
    } else if (a.Is("--format")) {
      format = a.Value();
      if (format != "text" && format != "markdown" && format != "json") {
        throw ConfigError("", "--format", "must be text, markdown or json, got '" + format + "'");
      }
    } else if (a.Is("--counter")) {
      counters.push_back(compare::ParseCounterSpec(a.Value()));
    } else if (a.Is("--out")) {
      out_file = a.Value();
    } else if (a.Is("--bench")) {
      bench = true;
    } else if (a.Is("--all")) {
      all = true;
    } else if (a.Is("--strict")) {
      strict = true;
    } else if (a.Is("--fdr")) {
      options.fdr = true;
    } else if (a.Is("--fail-on-effect")) {
      options.fail_on_effect = true;
    } else if (a.IsOption()) {
      a.Unknown();
    } else {
      inputs.push_back(a.arg());
    }
  }
  if (inputs.size() != 2) {
    throw ConfigError(
        "", "", "needs exactly two inputs, BASE and NEW, got " + std::to_string(inputs.size()));
  }
  if (!counters.empty() && !bench) throw ConfigError("", "--counter", "only with --bench");
  compare::ValidateOptions(options);

  // load both sides completely before comparing
  compare::Report report;
  if (bench) {
    const compare::BenchSet base = compare::LoadBenchSet(inputs[0]);
    const compare::BenchSet next = compare::LoadBenchSet(inputs[1]);
    report = compare::CompareBenchSets(base, next, counters, options);
  } else {
    // a result set of another schema version cannot be read: not comparable (exit 2)
    std::string version_error;
    compare::ResultSet base, next;
    try {
      base = compare::LoadResultSet(inputs[0]);
      next = compare::LoadResultSet(inputs[1]);
    } catch (const ConfigError& e) {
      if (e.path() != "/schema_version") throw;
      version_error = e.what();
    }
    if (!version_error.empty()) {
      report = compare::NotComparable("results", inputs[0], inputs[1], options, version_error);
      std::fputs(Format(report, format, all).c_str(), stdout);
      if (!out_file.empty()) WriteFileAtomic(out_file, Format(report, format, all));
      std::fprintf(stderr, "adaptbench compare: %s\n", version_error.c_str());
      return 2;
    }
    report = compare::CompareResultSets(base, next, options);
  }
  const std::string text = Format(report, format, all);
  std::fputs(text.c_str(), stdout);
  if (!out_file.empty()) WriteFileAtomic(out_file, text);

  // missing in NEW: a regression only with --strict
  bool missing = !report.only_base.empty();
  for (const compare::Item& item : report.items) missing = missing || !item.only_base.empty();
  const bool different = !report.different_config.empty();
  if (strict && missing) {
    std::fprintf(stderr, "adaptbench compare: items missing in %s (--strict)\n", inputs[1].c_str());
  }
  if (strict && different) {
    std::fprintf(stderr,
                 "adaptbench compare: %zu groups ran different configurations in %s and %s "
                 "(--strict)\n",
                 report.different_config.size(), inputs[0].c_str(), inputs[1].c_str());
  }
  if (strict && (missing || different)) return 1;
  return compare::ExitCode(report);
}

}  // namespace adb::app
