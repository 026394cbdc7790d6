// The adaptbench command-line entry point: dispatches to one subcommand.

#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "app/commands.h"
#include "common/config_error.h"
#include "common/terminal.h"
#include "harness/sweep.h"
#include "learn/learn_command.h"
#include "results/document.h"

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
    {"index", "rebuild a result directory's store (results.sqlite) from its cells",
     adb::app::RunIndexCommand},
    {"compare", "compare two result sets or benchmark files (regression gate)",
     adb::app::RunCompareCommand},
    {"history", "the page of the nightlies' metrics and benchmarks over commits",
     adb::app::RunHistoryCommand},
    {"learn", "train and test LWPR or a sparse GP offline on CSV data",
     adb::learn::RunLearnCommand},
    {"snapshot", "draw one pose of a robot offscreen into a PNG file",
     adb::app::RunSnapshotCommand},
    {"report", "write the HTML report of a result directory", adb::app::RunReportCommand},
};

void PrintUsage(std::FILE* out) {
  std::fprintf(out, "usage: adaptbench <command> [options]\n\ncommands:\n");
  for (const Command& c : kCommands) std::fprintf(out, "  %-10s %s\n", c.name, c.summary);
  std::fprintf(out,
               "\n'adaptbench <command> --help' describes one command; "
               "'adaptbench --version' says which build this is.\n");
}

// "adaptbench 0.1.0 (commit 1a2b3c4d5e6f, modified), result schema 1"
void PrintVersion() {
  const nlohmann::json meta = adb::harness::CollectRunMeta();
  const nlohmann::json& git = meta.at("git");
  std::string commit = "unknown commit";
  if (git.at("commit").is_string()) {
    commit = "commit " + git.at("commit").get<std::string>().substr(0, 12);
    if (git.at("dirty") == true) commit += ", modified";
  }
  std::printf("adaptbench %s (%s), result schema %d\n",
              meta.at("adaptbench_version").get<std::string>().c_str(), commit.c_str(),
              adb::results::kSchemaVersion);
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
  if (name == "--version" || name == "version") {
    PrintVersion();
    return 0;
  }
  const std::vector<std::string> args(argv + 2, argv + argc);
  for (const Command& c : kCommands) {
    if (name != c.name) continue;
    // the per-command boundary: bad input exits 2, anything else 1
    try {
      return c.run(args);
    } catch (const adb::ConfigError& e) {
      std::fprintf(stderr, "adaptbench %s: error: %s\n", c.name,
                   adb::TerminalSafe(e.what()).c_str());
      return 2;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "adaptbench %s: error: %s\n", c.name,
                   adb::TerminalSafe(e.what()).c_str());
      return 1;
    }
  }
  std::fprintf(stderr, "adaptbench: unknown command '%s'\n\n", adb::TerminalSafe(name).c_str());
  PrintUsage(stderr);
  return 2;
}
