#pragma once

/// @file
/// `adaptbench report`: the HTML report of a result directory (and its comparison with a
/// baseline): summary tables with 95 % confidence intervals, learning curves, tracking error
/// around context switches, noise robustness, heatmaps, context estimates, snapshots, the
/// papers' headline figures beside ours, failures and run metadata; one self-contained
/// index.html (report/page.h) plus the copied snapshot images.

#include <cstdint>
#include <filesystem>
#include <string>

#include "report/page.h"
#include "report/results.h"

namespace adb::report {

/// Significance level of the baseline comparison's Mann–Whitney U tests.
inline constexpr double kAlpha = 0.05;

/// What WriteReport wrote.
struct ReportSummary {
  std::filesystem::path index;  ///< OUT/index.html
  int charts = 0;
  int snapshots = 0;         ///< images copied
  std::uintmax_t bytes = 0;  ///< size of index.html [bytes]
};

/// Builds the report page of `results`, compared with `baseline` when it is not null.
/// `reports_dir` holds the front end and paper_figures.json (the papers' headline numbers).
Page BuildReport(const Results& results, const Results* baseline,
                 const std::filesystem::path& reports_dir);

/// Builds the report and writes it to `out`: the snapshot images first (out/snapshots/...),
/// index.html last and atomically.
/// @throws std::exception (ConfigError) on a missing front end or unwritable output.
ReportSummary WriteReport(const Results& results, const Results* baseline,
                          const std::filesystem::path& out,
                          const std::filesystem::path& reports_dir);

}  // namespace adb::report
