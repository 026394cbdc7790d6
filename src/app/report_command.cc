// `adaptbench report`: the HTML report of a result directory.

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include "app/commands.h"
#include "common/args.h"
#include "common/config_error.h"
#include "common/terminal.h"
#include "report/html_report.h"
#include "report/page.h"
#include "report/results.h"

namespace adb::app {
namespace {

void PrintHelp() {
  std::printf(
      "usage: adaptbench report RESULTS_DIR [--baseline OTHER_RESULTS_DIR] [--out DIR]\n"
      "                         [--allow-invalid] [--reports DIR]\n\n"
      "Writes a static HTML report of a result directory of 'adaptbench run' or 'merge' to DIR\n"
      "(default RESULTS_DIR/report): index.html, which opens from file:// with no network\n"
      "(the charts' libraries are inlined), and the arm snapshots it shows. It holds summary\n"
      "tables with 95%% confidence intervals, learning curves, tracking error around context\n"
      "switches, noise robustness, heatmaps, context and load estimates, snapshots, the papers'\n"
      "headline figures beside ours, failures and run metadata.\n\n"
      "  --baseline DIR   compare every metric with another result directory by the gate of\n"
      "                   'adaptbench compare' (cells of the same configuration pair by seed:\n"
      "                   a paired t test of the per-seed log ratios; seeds that are copies,\n"
      "                   '1 distinct seed', by the minimum effect alone; unpaired values a\n"
      "                   Mann-Whitney U test; a change of at least 5%% with p < 0.05 counts);\n"
      "                   the section opens with compare's verdict (regression, improvement,\n"
      "                   mixed, unchanged, identical, not comparable), regressions highlighted\n"
      "  --out DIR        where to write the report\n"
      "  --allow-invalid  list unreadable, invalid or missing cell files, and a summary.json\n"
      "                   that disagrees with the cells, in the report instead of stopping\n"
      "                   with an error (every number is computed from the readable cells)\n"
      "  --reports DIR    the report front end (default: $ADB_REPORTS_DIR, else the source\n"
      "                   tree's reports/, whose node_modules ci/setup.sh installs)\n\n"
      "Every number is computed from the cells; a summary.json that disagrees with them (edited,\n"
      "copied from another run, a cell deleted) is an error naming the field. Files in cells/\n"
      "that sweep.json does not list are skipped and named. The report is written into a\n"
      "temporary directory beside DIR and swapped in whole.\n\n"
      "exit status: 0 written, 2 bad input (a missing directory, an invalid cell file, a\n"
      "summary that disagrees with the cells, mixed schema versions, a missing front end, an\n"
      "--out that is a result directory's own file).\n");
}

}  // namespace

int RunReportCommand(Args args) {
  std::optional<std::filesystem::path> results_dir, baseline_dir, out, reports;
  bool allow_invalid = false;
  ArgReader a(args, "report");
  while (a.Next()) {
    if (a.Is("--help", "-h")) {
      PrintHelp();
      return 0;
    } else if (a.Is("--baseline")) {
      baseline_dir = a.Value();
    } else if (a.Is("--out")) {
      out = a.Value();
    } else if (a.Is("--reports")) {
      reports = a.Value();
    } else if (a.Is("--allow-invalid")) {
      allow_invalid = true;
    } else if (a.IsOption()) {
      a.Unknown();
    } else if (results_dir) {
      throw ConfigError("", a.arg(), "one result directory only (compare with --baseline)");
    } else {
      results_dir = a.arg();
    }
  }
  if (!results_dir)
    throw ConfigError("", "", "no result directory (see 'adaptbench report --help')");
  const auto start = std::chrono::steady_clock::now();
  const report::Results results = report::ReadResults(*results_dir, allow_invalid);
  std::optional<report::Results> baseline;
  if (baseline_dir) baseline = report::ReadResults(*baseline_dir, allow_invalid);
  const std::filesystem::path out_dir = out ? *out : *results_dir / "report";
  const report::ReportSummary s =
      report::WriteReport(results, baseline ? &*baseline : nullptr, out_dir,
                          reports ? *reports : report::DefaultReportsDir());
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("report: %s (%d charts, %d snapshots, %.0f KB, %.2f s)\n", s.index.c_str(), s.charts,
              s.snapshots, static_cast<double>(s.bytes) / 1024.0, seconds);
  for (const std::string& f : results.foreign) {
    std::printf("skipped: %s (no cell of its result directory: sweep.json does not list it)\n",
                TerminalSafe(f).c_str());
  }
  for (const std::string& p : results.summary_problems) {
    std::printf("note: %s\n", TerminalSafe(p).c_str());
  }
  const std::size_t unreadable = results.unreadable.size() - results.foreign.size();
  if (unreadable > 0) {
    std::printf("note: %zu unreadable cell files are listed in the report\n", unreadable);
  }
  return 0;
}

}  // namespace adb::app
