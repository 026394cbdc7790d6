// `adaptbench merge`: combines the result directories of shards (or of several runs) into one.

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "app/commands.h"
#include "common/args.h"
#include "common/config_error.h"
#include "common/json_io.h"
#include "common/terminal.h"
#include "harness/sweep.h"
#include "harness/sweep_config.h"
#include "methods/builtin.h"

namespace adb::app {
namespace {

void PrintHelp() {
  std::printf(
      "usage: adaptbench merge DIR... --out OUT [--overwrite] [--partial]\n\n"
      "Combines result directories written by 'adaptbench run' (for instance the shards\n"
      "--shard 0/N ... N-1/N of one sweep) into OUT: the union of their cells, a merged\n"
      "sweep.json and a summary.json recomputed over all of them. A cell found in several\n"
      "directories is kept once; a finished copy wins over a failed one, and two finished\n"
      "copies with different results are an error. Refused, since one summary would mix them:\n"
      "cells of one (robot, method, load, noise) group run with different configurations\n"
      "(the first differing field is named), and an input whose summary.json disagrees with\n"
      "its cells. Files in cells/ that an input's sweep.json does not list are skipped and\n"
      "named. Nothing is written on error.\n\n"
      "  --overwrite  replace the results OUT holds (else refused: old cells would stay beside\n"
      "               the merged ones)\n"
      "  --partial    merge shards of a sweep although some are missing (else refused,\n"
      "               naming them): their cells are listed as not run when the sweep file\n"
      "               the shards ran is still there, unchanged\n\n"
      "exit status: 0 merged, 2 bad input (a missing or invalid directory, conflicting cells,\n"
      "different configurations, missing shards, an OUT that holds results).\n");
}

}  // namespace

int RunMergeCommand(Args args) {
  std::vector<std::filesystem::path> inputs;
  std::string out;
  harness::MergeOptions options;
  ArgReader a(args, "merge");
  while (a.Next()) {
    if (a.Is("--help", "-h")) {
      PrintHelp();
      return 0;
    } else if (a.Is("--out")) {
      out = a.Value();
    } else if (a.Is("--overwrite")) {
      options.overwrite = true;
    } else if (a.Is("--partial")) {
      options.partial = true;
    } else if (a.IsOption()) {
      a.Unknown();
    } else {
      inputs.emplace_back(a.arg());
    }
  }
  if (inputs.empty()) throw ConfigError("", "", "no result directories to merge");
  if (out.empty()) throw ConfigError("", "--out", "required: the merged result directory");
  // the cells of missing shards (--partial) come from the sweep file the shards ran
  const harness::MethodRegistry& registry = methods::BuiltinMethods();
  options.plan = [&](const std::string& sweep_file) {
    return harness::LoadSweepFile(sweep_file, registry, harness::BuiltinSweepResolvers(registry),
                                  AssetsDir(""));
  };
  const harness::SweepResult r = harness::MergeResults(inputs, out, options);
  std::printf("merged %zu directories: %d cells (%d ok, %d diverged, %d failed)\n", inputs.size(),
              r.total, r.ok, r.diverged, r.failed);
  for (const std::filesystem::path& f : r.foreign) {
    std::printf("skipped: %s (no cell of its result directory: sweep.json does not list it)\n",
                TerminalSafe(f.string()).c_str());
  }
  if (!r.missing_shards.empty()) {
    std::string names;
    for (const int i : r.missing_shards) names.append(1, ' ').append(std::to_string(i));
    std::printf("partial: shards%s missing; %d cells listed as not run\n", names.c_str(),
                r.not_run);
  }
  std::printf("results: %s/cells/\nsummary: %s/summary.json\n", out.c_str(), out.c_str());
  if (ReadJsonFile(std::filesystem::path(out) / "sweep.json").at("sweep").is_null()) {
    std::printf(
        "note: the inputs come from different sweeps; the merged sweep.json lists them "
        "under merged_from\n");
  }
  return 0;
}

}  // namespace adb::app
