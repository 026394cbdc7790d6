// `adaptbench merge`: combines the result directories of shards (or of several runs) into one.

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "app/commands.h"
#include "common/args.h"
#include "common/config_error.h"
#include "common/json_io.h"
#include "harness/sweep.h"

namespace adb::app {
namespace {

void PrintHelp() {
  std::printf(
      "usage: adaptbench merge DIR... --out OUT\n\n"
      "Combines result directories written by 'adaptbench run' (for instance the shards\n"
      "--shard 0/N ... N-1/N of one sweep) into OUT: the union of their cells, a merged\n"
      "sweep.json and a summary.json recomputed over all of them. A cell found in several\n"
      "directories is kept once; a finished copy wins over a failed one, and two finished\n"
      "copies with different results are an error. Nothing is written on error.\n\n"
      "exit status: 0 merged, 2 bad input (a missing or invalid directory, conflicting cells).\n");
}

}  // namespace

int RunMergeCommand(Args args) {
  std::vector<std::filesystem::path> inputs;
  std::string out;
  ArgReader a(args, "merge");
  while (a.Next()) {
    if (a.Is("--help", "-h")) {
      PrintHelp();
      return 0;
    } else if (a.Is("--out")) {
      out = a.Value();
    } else if (a.IsOption()) {
      a.Unknown();
    } else {
      inputs.emplace_back(a.arg());
    }
  }
  if (inputs.empty()) throw ConfigError("", "", "no result directories to merge");
  if (out.empty()) throw ConfigError("", "--out", "required: the merged result directory");
  const harness::SweepResult r = harness::MergeResults(inputs, out);
  std::printf("merged %zu directories: %d cells (%d ok, %d diverged, %d failed)\n", inputs.size(),
              r.total, r.ok, r.diverged, r.failed);
  std::printf("results: %s/cells/\nsummary: %s/summary.json\n", out.c_str(), out.c_str());
  if (ReadJsonFile(std::filesystem::path(out) / "sweep.json").at("sweep").is_null()) {
    std::printf(
        "note: the inputs come from different sweeps; the merged sweep.json lists them "
        "under merged_from\n");
  }
  return 0;
}

}  // namespace adb::app
