#pragma once

/// @file
/// The history page: one self-contained index.html (report/page.h) with the nightlies, the
/// regressions and change points found, and one chart per tracked quantity (a metric of the
/// results, or a benchmark file's real_time, cpu_time or counter) with a line per group or
/// benchmark over the nightlies, normalised to its first nightly; tooltips give the commit,
/// date, value and the step's verdict; regressions, improvements and change points are marked.

#include <filesystem>

#include "compare/history.h"
#include "report/page.h"

namespace adb::compare {

/// Whether the page charts a series: metrics and counters with a known direction (a metric
/// like adaptation_censored is in history.json but not charted).
bool Charted(const HistorySeries& s);

/// The Vega-Lite specifications of the page, one per (kind, source, quantity) in first-seen
/// order, with their titles (charted series only).
std::vector<std::pair<std::string, nlohmann::json>> HistoryCharts(const HistoryModel& model);

/// Writes `out`/index.html and `out`/history.json (atomically).
/// @throws std::exception if a file cannot be written.
void WriteHistoryPage(const HistoryModel& model, const std::filesystem::path& out,
                      const report::PageAssets& assets);

}  // namespace adb::compare
