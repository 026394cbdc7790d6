// The adaptbench command-line entry point: dispatches to one subcommand.

#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "app/commands.h"
#include "common/config_error.h"
#include "learn/learn_command.h"

namespace {

struct Command {
  const char* name;
  const char* summary;
  int (*run)(adb::app::Args);
};

constexpr Command kCommands[] = {
    {"demo", "simulate both arms briefly and print the figures", adb::app::RunDemo},
    {"run", "run a sweep (robot x method x load x noise x seed)", adb::app::RunSweepCommand},
    {"merge", "combine result directories (shards) into one", adb::app::RunMergeCommand},
    {"compare", "compare two result sets or benchmark files (regression gate)",
     adb::app::RunCompareCommand},
    {"history", "the page of the nightlies' metrics and benchmarks over commits",
     adb::app::RunHistoryCommand},
    {"learn", "train and test LWPR offline on CSV data", adb::learn::RunLearnCommand},
    {"snapshot", "draw one pose of a robot offscreen into a PNG file",
     adb::app::RunSnapshotCommand},
    {"report", "write the HTML report of a result directory", adb::app::RunReportCommand},
};

void PrintUsage(std::FILE* out) {
  std::fprintf(out, "usage: adaptbench <command> [options]\n\ncommands:\n");
  for (const Command& c : kCommands) std::fprintf(out, "  %-10s %s\n", c.name, c.summary);
  std::fprintf(out, "\n'adaptbench <command> --help' describes one command.\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    PrintUsage(stderr);
    return 2;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    PrintUsage(stdout);
    return 0;
  }
  const std::vector<std::string> args(argv + 2, argv + argc);
  for (const Command& c : kCommands) {
    if (name != c.name) continue;
    // the per-command boundary: bad input exits 2, anything else 1
    try {
      return c.run(args);
    } catch (const adb::ConfigError& e) {
      std::fprintf(stderr, "adaptbench %s: error: %s\n", c.name, e.what());
      return 2;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "adaptbench %s: error: %s\n", c.name, e.what());
      return 1;
    }
  }
  std::fprintf(stderr, "adaptbench: unknown command '%s'\n\n", name.c_str());
  PrintUsage(stderr);
  return 2;
}
