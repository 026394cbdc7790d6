#pragma once

/// @file
/// The subcommands of the adaptbench CLI. Each takes the arguments after its name and returns
/// the process exit code: 0 success, 1 a run failed, 2 bad input (printed on stderr).

#include <filesystem>
#include <span>
#include <string>

namespace adb::app {

using Args = std::span<const std::string>;

/// `adaptbench demo`: a short simulation of both arms that prints its figures.
int RunDemo(Args args);

/// `adaptbench run --sweep SWEEP.json --out DIR [--jobs N] [--shard i/N] [--resume]
/// [--no-render] [--assets DIR]`: runs a sweep's grid and writes one JSON file per cell, a summary
/// and the resolved sweep (harness/sweep.h). Exit 0 all cells finished, 1 some failed, 2 bad input.
int RunSweepCommand(Args args);

/// `adaptbench merge DIR... --out OUT`: combines result directories (shards) into one.
int RunMergeCommand(Args args);

/// `adaptbench index DIR`: rebuilds DIR/results.sqlite from DIR/cells/ (results/store.h). Exit 0
/// rebuilt, 1 some cell files invalid (left out), 2 bad input.
int RunIndexCommand(Args args);

/// `adaptbench snapshot --robot NAME --out FILE.png [--q ...] [--payload ...]`: draws one pose
/// of a robot with the offscreen renderer.
int RunSnapshotCommand(Args args);

/// The assets directory: `flag` (--assets) when given, else $ADB_ASSETS, else the source tree's
/// assets/. @throws ConfigError if it does not exist.
std::filesystem::path AssetsDir(const std::string& flag);

/// `adaptbench report RESULTS_DIR [--baseline DIR] [--out DIR] [--allow-invalid]`: writes the
/// HTML report of a result directory (report/html_report.h). Exit 0 written, 2 bad input.
int RunReportCommand(Args args);

/// `adaptbench compare BASE NEW [--alpha A] [--min-effect E] [--format F] [--bench]`: the
/// statistical comparison of two result sets or benchmark files (compare/compare.h). Exit 0
/// nothing regressed, 1 something regressed, 2 bad input.
int RunCompareCommand(Args args);

/// `adaptbench history HISTORY_DIR --out DIR`: the page of the nightlies' metrics and
/// benchmarks over commits (compare/history.h). Exit 0 written, 2 bad input.
int RunHistoryCommand(Args args);

}  // namespace adb::app
