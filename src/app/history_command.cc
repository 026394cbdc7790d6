// `adaptbench history`: the page of every tracked metric and benchmark over the nightlies of a
// history directory (compare/history.h, compare/history_page.h).

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "app/commands.h"
#include "common/args.h"
#include "common/config_error.h"
#include "compare/history.h"
#include "compare/history_page.h"
#include "report/page.h"

namespace adb::app {
namespace {

void PrintHelp() {
  std::printf(
      "usage: adaptbench history HISTORY_DIR --out DIR [--alpha 0.05] [--min-effect 0.05]\n"
      "                          [--counter NAME[:higher|:lower]]... [--reports DIR]\n\n"
      "Writes DIR/index.html, a self-contained page of every tracked result metric and\n"
      "benchmark over the nightlies in HISTORY_DIR (entries <date>_<commit>/ written by\n"
      "ci/nightly.sh: nightly.json, results/, bench/*.json), and DIR/history.json. Each\n"
      "nightly is compared with the previous one by the test of 'adaptbench compare' (result\n"
      "metrics of the same configuration: a paired t test of the per-seed log ratios; seeds\n"
      "that are copies, '1 distinct seed': the minimum effect alone; benchmark repetitions and\n"
      "unpaired values: a two-sided Mann-Whitney U test); the regressions and improvements\n"
      "are marked, and change points over each series are found\n"
      "by binary segmentation of the medians with a permutation test of the best split.\n"
      "Entries without nightly.json (unfinished runs) are skipped and listed.\n\n"
      "options:\n"
      "  --alpha A        significance level of the step test and the change points (default "
      "0.05)\n"
      "  --min-effect E   smallest relative change that counts (default 0.05; a change of\n"
      "                   exactly E counts)\n"
      "  --counter C      benchmark counters to track besides real_time and cpu_time\n"
      "                   (default items_per_second; rates are higher-better)\n"
      "  --reports DIR    the page's front end (default $ADB_REPORTS_DIR, else the source\n"
      "                   tree's reports/)\n\n"
      "exit status: 0 written, 2 bad input.\n");
}

}  // namespace

int RunHistoryCommand(Args args) {
  compare::CompareOptions options;
  std::vector<compare::CounterSpec> counters;
  std::string history, out, reports;
  ArgReader a(args, "history");
  while (a.Next()) {
    if (a.Is("--help", "-h")) {
      PrintHelp();
      return 0;
    } else if (a.Is("--out")) {
      out = a.Value();
    } else if (a.Is("--alpha")) {
      options.alpha = a.Number();
    } else if (a.Is("--min-effect")) {
      options.min_effect = a.Number();
    } else if (a.Is("--counter")) {
      counters.push_back(compare::ParseCounterSpec(a.Value()));
    } else if (a.Is("--reports")) {
      reports = a.Value();
    } else if (a.IsOption()) {
      a.Unknown();
    } else if (history.empty()) {
      history = a.arg();
    } else {
      throw ConfigError("", a.arg(), "one history directory only");
    }
  }
  if (history.empty()) throw ConfigError("", "", "no history directory given");
  if (out.empty()) throw ConfigError("", "--out", "required: the page's directory");
  compare::ValidateOptions(options);
  if (counters.empty()) counters.push_back(compare::ParseCounterSpec("items_per_second"));

  // everything is read and checked before the page is written
  const report::PageAssets assets = report::LoadPageAssets(
      reports.empty() ? report::DefaultReportsDir() : std::filesystem::path(reports));
  std::vector<std::string> skipped;
  std::vector<compare::HistoryEntry> entries = compare::LoadHistory(history, &skipped);
  compare::ChangePointOptions cp;
  cp.alpha = options.alpha;
  cp.min_effect = options.min_effect;
  compare::HistoryModel model = compare::BuildHistory(std::move(entries), options, counters, cp);
  model.skipped = skipped;
  compare::WriteHistoryPage(model, out, assets);
  int regressions = 0, change_points = 0;
  for (const compare::HistorySeries& s : model.series) {
    change_points += static_cast<int>(s.change_points.size());
    for (const compare::HistoryPoint& p : s.points)
      regressions += p.verdict == compare::Verdict::kRegressed;
  }
  std::printf("history: %zu nightlies, %zu series, %d step regressions, %d change points\n",
              model.entries.size(), model.series.size(), regressions, change_points);
  for (const std::string& s : skipped) std::printf("skipped: %s\n", s.c_str());
  std::printf("page: %s/index.html\n", out.c_str());
  return 0;
}

}  // namespace adb::app
