// `adaptbench run`: validates a sweep file, runs its grid on a thread pool and writes the results.

#include <charconv>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>

#include "app/commands.h"
#include "common/args.h"
#include "common/build_info.h"
#include "common/config_error.h"
#include "common/terminal.h"
#include "harness/episode.h"
#include "harness/snapshots.h"
#include "harness/sweep.h"
#include "harness/sweep_config.h"
#include "methods/builtin.h"
#ifdef ADB_HAVE_RENDER
#include "render/cell_snapshots.h"
#include "render/renderer.h"
#endif

namespace adb::app {
namespace {

namespace fs = std::filesystem;

// a word the shell reads back as it is: quoted when it holds anything but safe characters
std::string ShellWord(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                        "0123456789_-./+=:,@%") == std::string::npos) {
    return s;
  }
  std::string out = "'";
  for (const char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

void PrintHelp() {
  std::printf(
      "usage: adaptbench run --sweep SWEEP.json --out DIR [--jobs N] [--shard i/N]\n"
      "                      [--resume | --overwrite] [--schedule longest-first|grid]\n"
      "                      [--no-render] [--assets DIR]\n\n"
      "Runs every cell of the sweep's grid robot x method x load x noise x seed and writes\n"
      "  DIR/cells/<id>.json   one file per cell (assets/schema/cell.schema.json)\n"
      "  DIR/summary.json      mean, std and 95%% CI over seeds per (robot, method, load, noise)\n"
      "  DIR/sweep.json        the resolved sweep, its grid and the cells of this directory\n"
      "The sweep file is validated completely first; bad input writes nothing.\n\n"
      "options:\n"
      "  --sweep FILE   the sweep file (assets/sweeps/*.json)\n"
      "  --out DIR      the result directory (created)\n"
      "  --jobs N       cells run in parallel (default: the number of hardware threads)\n"
      "  --shard i/N    run only cells k with k mod N = i (0 <= i < N); merge the shards'\n"
      "                 directories with 'adaptbench merge'\n"
      "  --resume       keep the finished cells of an earlier run of this sweep into DIR, run\n"
      "                 the others; cells of another configuration are moved to DIR/set_aside/\n"
      "  --overwrite    DIR holds an earlier run's results: delete them first (without\n"
      "                 --resume or --overwrite such a DIR is refused)\n"
      "  --schedule S   longest-first (default): cells start in decreasing order of their\n"
      "                 expected cost (robot, method, episode length; the costs an earlier run\n"
      "                 recorded in DIR), so no worker idles at the end; grid: in grid order\n"
      "  --no-render    skip the snapshots the sweep asks for\n"
      "  --assets DIR   robots, loads and payloads (default: $ADB_ASSETS, else the source\n"
      "                 tree's assets/)\n\n"
      "Ctrl-C (SIGINT) or SIGTERM stops the run: no new cell starts, the running ones finish\n"
      "(a second signal abandons them), the summary of the finished cells is written and the\n"
      "command to resume printed.\n\n"
      "exit status: 0 every cell finished (diverged cells count as finished), 1 some cell\n"
      "failed, 2 bad input, 130 / 143 interrupted by SIGINT / SIGTERM.\n");
}

int ParseJobs(const std::string& text) {
  int jobs = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), jobs);
  if (ec != std::errc() || ptr != text.data() + text.size() || jobs < 1) {
    throw ConfigError("", "--jobs", "must be a positive integer, got '" + text + "'");
  }
  return jobs;
}

}  // namespace

fs::path AssetsDir(const std::string& flag) {
  std::string dir = flag;
  std::string origin = "--assets";
  if (dir.empty()) {
    if (const char* env = std::getenv("ADB_ASSETS"); env != nullptr && *env != '\0') {
      dir = env;
      origin = "ADB_ASSETS";
    } else {
      dir = std::string(build::SourceDir()) + "/assets";
      origin = "the source tree";
    }
  }
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw ConfigError("", origin == "the source tree" ? "" : origin,
                      "assets directory " + dir + " (from " + origin + ") does not exist");
  }
  return fs::absolute(dir);
}

int RunSweepCommand(Args args) {
  std::string sweep_file, out_dir, assets;
  harness::SweepOptions options;
  bool render = true;
  ArgReader a(args, "run");
  while (a.Next()) {
    if (a.Is("--help", "-h")) {
      PrintHelp();
      return 0;
    } else if (a.Is("--sweep")) {
      sweep_file = a.Value();
    } else if (a.Is("--out")) {
      out_dir = a.Value();
    } else if (a.Is("--jobs", "-j")) {
      options.jobs = ParseJobs(a.Value());
    } else if (a.Is("--shard")) {
      options.shard = harness::ParseShard(a.Value());
    } else if (a.Is("--resume")) {
      options.resume = true;
    } else if (a.Is("--overwrite")) {
      options.overwrite = true;
    } else if (a.Is("--schedule")) {
      const std::string schedule = a.Value();
      if (schedule != "longest-first" && schedule != "grid") {
        throw ConfigError("", "--schedule",
                          "must be longest-first or grid, got '" + TerminalSafe(schedule) + "'");
      }
      options.longest_first = schedule == "longest-first";
    } else if (a.Is("--no-render")) {
      render = false;
    } else if (a.Is("--assets")) {
      assets = a.Value();
    } else {
      a.Unknown();
    }
  }
  if (sweep_file.empty()) throw ConfigError("", "--sweep", "required: the sweep file to run");
  if (out_dir.empty()) throw ConfigError("", "--out", "required: the result directory");
  if (options.resume && options.overwrite) {
    throw ConfigError("", "--overwrite", "contradicts --resume: keep the earlier cells or not");
  }
  options.out_dir = out_dir;
  options.handle_signals = true;

  // validate everything before the first file is written
  const harness::MethodRegistry& registry = methods::BuiltinMethods();
  const harness::Sweep sweep = harness::LoadSweepFile(
      sweep_file, registry, harness::BuiltinSweepResolvers(registry), AssetsDir(assets));

  // snapshots of the cells the sweep selects, when rendering is built in and not turned off
  harness::SnapshotSettings snapshot_settings;
  std::set<std::string> snapshot_cells;
  harness::RunOptions run_options;
  if (render && !sweep.snapshots.is_null()) {
#ifdef ADB_HAVE_RENDER
    if (render::RenderingAvailable()) {
      snapshot_settings =
          harness::ParseSnapshotSettings(sweep.snapshots, sweep.file, "snapshots", sweep.cells);
      for (std::size_t i = 0; i < sweep.cells.size(); ++i) {
        const harness::SweepCell c = sweep.cells.Cell(i, false);
        if (harness::SnapshotSelects(snapshot_settings, c)) snapshot_cells.insert(c.spec.id);
      }
      run_options.render = true;
      run_options.snapshots = &snapshot_settings;
      run_options.write_snapshots = render::MakeSnapshotWriter(snapshot_settings, options.out_dir);
    } else {
      std::fprintf(stderr,
                   "adaptbench run: rendering is unavailable (no OSMesa context could be "
                   "created); the sweep's snapshots are skipped\n");
    }
#else
    std::fprintf(stderr,
                 "adaptbench run: rendering is unavailable (built without OSMesa or "
                 "libpng); the sweep's snapshots are skipped\n");
#endif
  }
  const harness::CellRunner runner = [&](const harness::CellSpec& cell) {
    harness::RunOptions o = run_options;
    o.render = run_options.render && snapshot_cells.count(cell.id) > 0;
    return harness::RunEpisode(cell, registry, o);
  };
  const std::string dir = TerminalSafe(out_dir);
  std::string resume = "adaptbench run --sweep " + ShellWord(TerminalSafe(sweep_file)) + " --out " +
                       ShellWord(dir) + " --resume";
  if (options.shard.count > 1) {
    resume += " --shard " + std::to_string(options.shard.index) + "/" +
              std::to_string(options.shard.count);
  }
  // a second signal: the running cells are abandoned, what finished is summarised
  options.on_abandon = [&](const harness::SweepResult& r) {
    const char* what = r.interrupted_by == SIGTERM ? "SIGTERM" : "SIGINT";
    std::fprintf(stderr,
                 "interrupted by %s twice: %d running cells abandoned; %d of %d cells finished "
                 "(%d kept from an earlier run), %d not run; the summary covers the finished "
                 "ones\nsummary: %s/summary.json\nresume:  %s\n",
                 what, r.abandoned, r.total - r.not_run, r.total, r.resumed, r.not_run, dir.c_str(),
                 resume.c_str());
  };
  const auto t0 = std::chrono::steady_clock::now();
  const harness::SweepResult r = harness::RunSweep(sweep, runner, options);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::printf(
      "%s: %d cells (%d ok, %d diverged, %d failed; %d kept from an earlier run) in %.1f s "
      "(cells' CPU time %.1f s)\n",
      TerminalSafe(sweep.name).c_str(), r.total, r.ok, r.diverged, r.failed, r.resumed, wall,
      r.cpu_s);
  if (r.ran > 0) {
    std::printf(
        "parallel efficiency: %.2f (CPU time of the %d cells run %.1f s / (%.1f s x %d jobs))\n",
        r.parallel_efficiency, r.ran, r.ran_cpu_s, r.wall_s, r.jobs);
  }
  const int foreign = r.set_aside - static_cast<int>(r.set_aside_mismatched.size());
  if (foreign > 0) {
    std::printf("set aside: %d cell files of another configuration, moved to %s\n", foreign,
                TerminalSafe(r.set_aside_dir.string()).c_str());
  }
  if (!r.set_aside_mismatched.empty()) {
    std::printf(
        "set aside: %zu cell files whose labels, seed or configuration disagree with their id "
        "(edited?), moved to %s and run again:",
        r.set_aside_mismatched.size(), TerminalSafe(r.set_aside_dir.string()).c_str());
    for (const std::string& id : r.set_aside_mismatched) std::printf(" %s", id.c_str());
    std::printf("\n");
  }
  std::printf("results: %s/cells/\nsummary: %s/summary.json\n", dir.c_str(), dir.c_str());
  std::printf("report:  adaptbench report %s\n", ShellWord(dir).c_str());
  if (r.interrupted_by != 0) {
    const char* what = r.interrupted_by == SIGTERM ? "SIGTERM" : "SIGINT";
    std::fprintf(stderr,
                 "interrupted by %s: %d of %d cells finished (%d kept from an earlier run), %d "
                 "not run; the summary covers the finished ones\nresume:  %s\n",
                 what, r.total - r.not_run, r.total, r.resumed, r.not_run, resume.c_str());
  }
  return r.ExitCode();
}

}  // namespace adb::app
