#include "harness/sweep.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cinttypes>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <numeric>
#include <optional>
#include <set>
#include <thread>
#include <tuple>
#include <unordered_map>
#include <utility>

#include "common/build_info.h"
#include "common/config_error.h"
#include "common/json_io.h"
#include "common/terminal.h"
#include "results/result_dir.h"
#include "results/series_file.h"
#include "results/store.h"
#include "results/summary.h"

namespace adb::harness {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;
using results::CellDocument;

// the output of a shell command, or nullopt when it fails
std::optional<std::string> CommandOutput(const std::string& command) {
  std::FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return std::nullopt;
  std::string out;
  std::array<char, 256> buf{};
  std::size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) out.append(buf.data(), n);
  if (::pclose(pipe) != 0) return std::nullopt;
  return out;
}

// a path in single quotes for the shell
std::string ShellQuote(const std::string& s) {
  std::string out = "'";
  for (const char c : s) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

std::string Trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ' || s.back() == '\r')) s.pop_back();
  std::size_t b = 0;
  while (b < s.size() && s[b] == ' ') ++b;
  return s.substr(b);
}

// the first "model name" of /proc/cpuinfo
json CpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const std::size_t colon = line.find(':');
      if (colon != std::string::npos) return Trim(line.substr(colon + 1));
    }
  }
  return nullptr;
}

// UTC wall-clock time, ISO 8601 with milliseconds
std::string NowIso8601() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  const auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  ::gmtime_r(&t, &tm);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms));
  return buf;
}

std::string Pretty(const json& j) { return j.dump(1) + "\n"; }

// a temporary file left by an interrupted WriteFileAtomic: ".<name>.tmp.XXXXXX"
bool IsStaleTemp(const fs::path& p) {
  const std::string name = p.filename().string();
  return name.size() > 1 && name[0] == '.' && name.find(".tmp.") != std::string::npos;
}

void RemoveStaleTemps(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    if (e.is_regular_file() && IsStaleTemp(e.path())) fs::remove(e.path());
  }
}

// a cell file kept by --resume: a valid cell document, this id and configuration, finished,
// and every snapshot it lists still present; a file of another schema version stops the run.
// `*mismatched` tells a cell document that disagrees with its id and configuration (labels,
// seed, configuration hash: an edited file), to be set aside before the cell runs again.
std::optional<CellDocument> ReadFinishedCell(const fs::path& path, const SweepCell& cell,
                                             bool* mismatched) {
  *mismatched = false;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return std::nullopt;
  CellDocument doc;
  try {
    doc = results::ReadCellFile(path);
  } catch (const ConfigError& e) {
    if (e.path() == "/schema_version") throw;
    return std::nullopt;
  }
  const results::CellLabels want{cell.labels.robot, cell.labels.method, cell.labels.load,
                                 cell.labels.noise};
  if (doc.id != cell.spec.id || doc.config != cell.spec.config || ConfigId(doc.config) != doc.id ||
      doc.seed != cell.seed || doc.labels != want) {
    *mismatched = true;
    return std::nullopt;
  }
  if (doc.status != "ok" && doc.status != "diverged") return std::nullopt;
  try {
    for (const std::string& rel : doc.SnapshotFiles(path.string())) {
      if (!fs::is_regular_file(path.parent_path().parent_path() / rel, ec)) return std::nullopt;
    }
    results::CheckSeriesFile(path, doc);
  } catch (const ConfigError&) {
    return std::nullopt;
  }
  return doc;
}

std::string FormatDuration(double s) {
  char buf[32];
  if (s < 60) {
    std::snprintf(buf, sizeof buf, "%.1fs", s);
  } else if (s < 3600) {
    std::snprintf(buf, sizeof buf, "%dm%02ds", static_cast<int>(s) / 60, static_cast<int>(s) % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%dh%02dm", static_cast<int>(s) / 3600,
                  (static_cast<int>(s) / 60) % 60);
  }
  return buf;
}

// progress on a stream: counts, elapsed, ETA; one line per cell or one refreshing line. The ETA
// is the expected cost of the cells still queued and the rest of the running ones' (schedule.h),
// scaled by the ratio of the finished cells' wall time to their expected cost, over the workers
class Progress {
 public:
  Progress(std::FILE* out, ProgressMode mode, int total, int resumed, double queued_cost, int jobs)
      : out_(out),
        total_(total),
        done_(resumed),
        to_run_(total - resumed),
        jobs_(std::max(1, jobs)),
        queued_cost_(queued_cost),
        running_(static_cast<std::size_t>(std::max(1, jobs))),
        start_(Clock::now()) {
    if (mode == ProgressMode::kAuto) {
      mode = (out != nullptr && ::isatty(::fileno(out))) ? ProgressMode::kRefresh
                                                         : ProgressMode::kLines;
    }
    mode_ = out == nullptr ? ProgressMode::kOff : mode;
    if (mode_ != ProgressMode::kOff) {
      std::fprintf(out_, "sweep: %d cells to run, %d kept from an earlier run\n", to_run_, resumed);
      std::fflush(out_);
    }
  }

  // worker `slot` starts a cell expected to cost `cost`
  void CellStarted(int slot, double cost) {
    const std::lock_guard lock(mu_);
    queued_cost_ -= cost;
    running_[static_cast<std::size_t>(slot)] = {Clock::now(), cost, true};
  }

  void CellDone(int slot, const SweepCell& cell, CellStatus status, const std::string& error,
                double wall_s) {
    const std::lock_guard lock(mu_);
    Running& r = running_[static_cast<std::size_t>(slot)];
    r.active = false;
    done_cost_ += r.cost;
    done_wall_ += wall_s;
    ++done_;
    ++ran_;
    if (status == CellStatus::kFailed) ++failed_;
    if (mode_ == ProgressMode::kOff) return;
    const Clock::time_point now = Clock::now();
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double eta = Eta(now);
    const std::string counts = "[" + std::to_string(done_) + "/" + std::to_string(total_) + "]";
    const std::string times = "failed " + std::to_string(failed_) + " | elapsed " +
                              FormatDuration(elapsed) + " | ETA " + FormatDuration(eta);
    // labels come from the sweep file: no control character reaches the terminal
    const std::string what = TerminalSafe(cell.spec.id + " " + cell.labels.robot + " " +
                                          cell.labels.method + " " + cell.labels.load + " " +
                                          cell.labels.noise + " seed " + std::to_string(cell.seed));
    const std::string why = TerminalSafe(error);
    if (mode_ == ProgressMode::kLines) {
      std::fprintf(out_, "%s %-8s %s (%s) | %s\n", counts.c_str(), ToString(status), what.c_str(),
                   FormatDuration(wall_s).c_str(), times.c_str());
      if (status != CellStatus::kOk && !why.empty()) std::fprintf(out_, "    %s\n", why.c_str());
    } else {
      if (status != CellStatus::kOk) {
        std::fprintf(out_, "\r\x1b[K%s %s: %s\n", ToString(status), what.c_str(), why.c_str());
      }
      std::fprintf(out_, "\r\x1b[K%s %s", counts.c_str(), times.c_str());
    }
    std::fflush(out_);
  }

  void Finish() {
    if (mode_ == ProgressMode::kRefresh) std::fprintf(out_, "\n");
  }

 private:
  struct Running {
    Clock::time_point start;
    double cost = 0.0;
    bool active = false;
  };

  // the expected wall time left [s]: queued work shared by the workers, and at least the
  // longest rest of a running cell
  double Eta(Clock::time_point now) const {
    const double scale = done_cost_ > 0.0 ? done_wall_ / done_cost_ : 1.0;
    double running_rest = 0.0, longest_rest = 0.0;
    for (const Running& r : running_) {
      if (!r.active) continue;
      const double rest =
          std::max(0.0, r.cost * scale - std::chrono::duration<double>(now - r.start).count());
      running_rest += rest;
      longest_rest = std::max(longest_rest, rest);
    }
    return std::max(longest_rest, (std::max(0.0, queued_cost_) * scale + running_rest) / jobs_);
  }

  std::FILE* out_;
  ProgressMode mode_ = ProgressMode::kOff;
  std::mutex mu_;
  int total_, done_, to_run_, jobs_, ran_ = 0, failed_ = 0;
  double queued_cost_;                    // expected cost of the cells not started [s]
  double done_cost_ = 0, done_wall_ = 0;  // expected cost and wall time of the finished cells
  std::vector<Running> running_;          // by worker
  Clock::time_point start_;
};

// runs one cell, turning an exception into a failed outcome
CellOutcome RunOneCell(const CellRunner& runner, const SweepCell& cell) {
  try {
    return runner(cell.spec);
  } catch (const std::exception& e) {
    CellOutcome failed;
    failed.status = CellStatus::kFailed;
    failed.error = e.what();
    return failed;
  } catch (...) {
    CellOutcome failed;
    failed.status = CellStatus::kFailed;
    failed.error = "unknown exception";
    return failed;
  }
}

// JSON text of each label of an axis
std::vector<std::string> Quoted(const std::vector<std::string>& labels) {
  std::vector<std::string> out;
  for (const std::string& l : labels) out.push_back(json(l).dump());
  return out;
}

// sweep.json: the document of `index` with its grid and cell list written from the grid, one
// entry a line and straight to the file, so that a grid of a million cells is never held in
// memory, as a JSON tree or as text. A shard lists its own cells of the grid alone: the tasks of
// a Slurm array each write 1/N of the grid, not all of it N times.
void WriteSweepIndex(const fs::path& path, results::SweepIndex index, const SweepGrid& grid,
                     Shard shard) {
  index.grid = json::array();
  index.cells.clear();
  json rest = index.ToJson();
  rest.erase("grid");
  rest.erase("cells");
  const std::vector<std::string> robots = Quoted(grid.robot_labels()),
                                 methods = Quoted(grid.method_labels()),
                                 loads = Quoted(grid.load_labels()),
                                 noise = Quoted(grid.noise_labels());
  AtomicFileWriter out(path);
  out.Append("{\n \"grid\": [");
  std::string line;
  char buf[96];
  const std::size_t n = ShardSize(grid.size(), shard);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = ShardCellIndex(shard, k);
    const SweepGrid::Position p = grid.At(i);
    line.assign(k == 0 ? "\n  " : ",\n  ");
    std::snprintf(buf, sizeof buf,
                  "{\"id\": \"%016" PRIx64 "\", \"index\": %zu, \"load\": ", grid.IdHash(i), i);
    line.append(buf).append(loads[p.load]);
    line.append(", \"method\": ").append(methods[p.method]);
    line.append(", \"noise\": ").append(noise[p.noise]);
    line.append(", \"robot\": ").append(robots[p.robot]);
    std::snprintf(buf, sizeof buf, ", \"seed\": %" PRIu64, grid.seeds()[p.seed]);
    line.append(buf);
    if (const std::string& na = grid.NotApplicable(i); !na.empty())
      line.append(", \"not_applicable\": ").append(json(na).dump());
    line.append("}");
    out.Append(line);
  }
  out.Append("\n ],\n \"cells\": [");
  bool first = true;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = ShardCellIndex(shard, k);
    if (!grid.NotApplicable(i).empty()) continue;  // planned, listed under not_applicable
    std::snprintf(buf, sizeof buf, "%s\"%016" PRIx64 "\"", first ? "\n  " : ",\n  ",
                  grid.IdHash(i));
    out.Append(buf);
    first = false;
  }
  out.Append("\n ]");
  for (const auto& [key, value] : rest.items()) {
    // nested lines one step deeper (a dump holds no raw newline inside a string)
    const std::string text = value.dump(1);
    std::string indented;
    indented.reserve(text.size() + text.size() / 8);
    for (const char c : text) {
      indented += c;
      if (c == '\n') indented += ' ';
    }
    out.Append(",\n " + json(key).dump() + ": " + indented);
  }
  out.Append("\n}\n");
  out.Commit();
}

// the CPU time an earlier run recorded in each readable cell file (timing.cpu_s), by file stem
std::unordered_map<std::string, double> RecordedCosts(const std::vector<fs::path>& files) {
  std::unordered_map<std::string, double> out;
  for (const fs::path& f : files) {
    try {
      const json doc = ReadJsonFile(f);
      const json& cpu = doc.at("timing").at("cpu_s");
      if (cpu.is_number() && cpu.get<double>() >= 0.0) out[f.stem().string()] = cpu.get<double>();
    } catch (const std::exception&) {
      // an unreadable file or one without a cost tells nothing: the estimate stands
    }
  }
  return out;
}

// the CPU time of a finished cell, its wall time when the runner measured none
double CellCpuSeconds(const CellOutcome& outcome, double wall_s) {
  const json& t = outcome.timing;
  if (t.is_object() && t.contains("cpu_s") && t.at("cpu_s").is_number()) {
    return t.at("cpu_s").get<double>();
  }
  return wall_s;
}

// a not-applicable cell as sweep.json lists it: its grid entry with the reason
json NotApplicableEntry(const SweepCell& c) {
  return {{"id", c.spec.id},         {"index", c.index},          {"seed", c.seed},
          {"robot", c.labels.robot}, {"method", c.labels.method}, {"load", c.labels.load},
          {"noise", c.labels.noise}, {"reason", c.not_applicable}};
}

void Tally(const CellDocument& doc, SweepResult* result) {
  if (doc.status == "ok") ++result->ok;
  if (doc.status == "diverged") ++result->diverged;
  if (doc.status == "failed") ++result->failed;
  if (doc.timing.is_object() && doc.timing.contains("cpu_s") && doc.timing["cpu_s"].is_number()) {
    result->cpu_s += doc.timing["cpu_s"].get<double>();
  }
}

// an exclusive lock on a result directory for the life of a run (released when the process
// dies), so that a second run into it cannot take another's temporary files for stale ones
class DirLock {
 public:
  explicit DirLock(const fs::path& dir) {
    const fs::path file = dir / ".adaptbench.lock";
    fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw std::runtime_error("cannot open " + file.string());
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      throw ConfigError(
          "", "--out",
          dir.string() + " is in use by another adaptbench run (" + file.string() + " is locked)");
    }
  }
  ~DirLock() { ::close(fd_); }
  DirLock(const DirLock&) = delete;
  DirLock& operator=(const DirLock&) = delete;

 private:
  int fd_ = -1;
};

// an output directory: absent or a directory
void CheckOutDir(const fs::path& dir) {
  if (dir.empty()) throw ConfigError("", "--out", "no output directory given");
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) {
    throw ConfigError("", "--out", dir.string() + " exists and is not a directory");
  }
}

// the cell files (<id>.json) of a cells/ directory
std::vector<fs::path> CellFiles(const fs::path& cells_dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  if (!fs::is_directory(cells_dir, ec)) return out;
  for (const fs::directory_entry& e : fs::directory_iterator(cells_dir)) {
    if (e.is_regular_file() && e.path().extension() == ".json" && !IsStaleTemp(e.path())) {
      out.push_back(e.path());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Without --resume a directory that holds results is refused, or emptied of them with
// --overwrite (the cell files and the summary; sweep.json is written anew)
void ClaimOutDir(const fs::path& dir, const SweepOptions& options) {
  if (options.resume) return;
  const std::vector<fs::path> cells = CellFiles(dir / "cells");
  std::error_code ec;
  const bool summary = fs::exists(dir / "summary.json", ec);
  if (cells.empty() && !summary) return;
  if (!options.overwrite) {
    throw ConfigError(
        "", "--out",
        dir.string() + " holds the results of an earlier run (" + std::to_string(cells.size()) +
            " cell files): --resume keeps the finished cells of this sweep and runs the rest, "
            "--overwrite deletes them and starts afresh");
  }
  for (const fs::path& c : cells) {
    fs::remove(c);
    fs::remove(fs::path(c).replace_extension(".series"), ec);
  }
  fs::remove(dir / "summary.json", ec);
  results::RemoveStore(dir);
}

// With --resume, the cell files of another configuration (not in this sweep's grid) are moved
// to set_aside/ so that cells/ holds this sweep's alone, for report, merge and compare alike
int SetAsideForeignCells(const fs::path& dir, const SweepGrid& grid, fs::path* where) {
  const std::vector<fs::path> files = CellFiles(dir / "cells");
  if (files.empty()) return 0;
  std::vector<std::string> ids;
  ids.reserve(grid.size());
  for (std::size_t i = 0; i < grid.size(); ++i) ids.push_back(grid.Id(i));
  std::sort(ids.begin(), ids.end());
  int moved = 0;
  for (const fs::path& f : files) {
    if (std::binary_search(ids.begin(), ids.end(), f.stem().string())) continue;
    *where = dir / "set_aside";
    fs::create_directories(*where);
    fs::rename(f, *where / f.filename());
    const fs::path series = fs::path(f).replace_extension(".series");
    std::error_code ec;
    if (fs::exists(series, ec)) fs::rename(series, *where / series.filename());
    ++moved;
  }
  return moved;
}

// merge's output: not an input, and (without --overwrite) holding no results
void CheckMergeOut(const std::vector<fs::path>& inputs, const fs::path& out,
                   const MergeOptions& options) {
  std::error_code ec;
  for (const fs::path& in : inputs) {
    if (fs::exists(out, ec) && fs::equivalent(in, out, ec)) {
      throw ConfigError("", "--out",
                        out.string() + " is one of the inputs: merge into a new directory");
    }
  }
  if (!options.overwrite && results::HoldsResults(out)) {
    throw ConfigError("", "--out",
                      out.string() + " holds results (" +
                          std::to_string(CellFiles(out / "cells").size()) +
                          " cell files): their cells would mix with the merged ones; merge into a "
                          "new directory, or --overwrite replaces them");
  }
}

// --overwrite: the results of a directory removed (cell and series files, summary, sweep.json,
// the store)
void ClearResults(const fs::path& dir) {
  std::error_code ec;
  for (const fs::path& c : CellFiles(dir / "cells")) {
    fs::remove(c);
    fs::remove(fs::path(c).replace_extension(".series"), ec);
  }
  fs::remove(dir / "summary.json", ec);
  fs::remove(dir / "sweep.json", ec);
  results::RemoveStore(dir);
}

// The shards of one sweep that no input holds: refused without --partial; with it, the grid
// entries of their cells (when `plan` expands the shards' sweep file and gives the inputs' ids
// at their grid positions: the file unchanged).
void MissingShards(const std::map<int, std::set<int>>& shards, const fs::path& index_file,
                   const json& sweep_file, const std::set<std::string>& sweep_ids,
                   const MergeOptions& options, const json& input_grid, SweepResult* result,
                   std::vector<json>* missing_grid) {
  if (sweep_ids.size() != 1 || sweep_ids.begin()->empty() || shards.size() != 1) return;
  const int count = shards.begin()->first;
  const std::set<int>& given = shards.begin()->second;
  std::vector<int> missing;
  std::string names;
  for (int i = 0; i < count; ++i) {
    if (given.count(i) > 0) continue;
    missing.push_back(i);
    names += (names.empty() ? "" : ", ") + std::to_string(i) + "/" + std::to_string(count);
  }
  if (missing.empty()) return;
  if (!options.partial) {
    throw ConfigError(index_file.string(), "/shard",
                      "the inputs are " + std::to_string(given.size()) + " of the " +
                          std::to_string(count) + " shards of sweep " + *sweep_ids.begin() +
                          ": shard " + names +
                          " missing (their cells would be absent from the summary); merge every "
                          "shard, or --partial to merge these with the missing cells listed as "
                          "not run");
  }
  result->missing_shards = missing;
  if (!options.plan || !sweep_file.is_string()) return;
  std::optional<Sweep> sweep;
  try {
    sweep.emplace(options.plan(sweep_file.get<std::string>()));
  } catch (const std::exception&) {
    return;  // the sweep file is gone or no longer expands: the shards are named only
  }
  const SweepGrid& grid = sweep->cells;
  // the expansion must give the inputs' ids at their grid positions
  for (const json& g : input_grid) {
    const json& i = g.value("index", json());
    if (!i.is_number_unsigned() || i.get<std::size_t>() >= grid.size() ||
        grid.Id(i.get<std::size_t>()) != g.at("id").get<std::string>()) {
      return;
    }
  }
  for (const int m : missing) {
    const Shard shard{m, count};
    for (std::size_t k = 0; k < ShardSize(grid.size(), shard); ++k) {
      const SweepCell c = grid.Cell(ShardCellIndex(shard, k), false);
      json g = {{"id", c.spec.id},         {"index", c.index},
                {"load", c.labels.load},   {"method", c.labels.method},
                {"noise", c.labels.noise}, {"robot", c.labels.robot},
                {"seed", c.seed}};
      if (!c.not_applicable.empty()) g["not_applicable"] = c.not_applicable;
      missing_grid->push_back(std::move(g));
    }
  }
}

// SIGINT / SIGTERM: the first asks the run to stop (the running cells finish); the second
// abandons the running cells (the summary of the finished ones is still written) and restores
// the default action, so that a third kills the process: the atomic writes leave no partial
// file either way
std::atomic<int> g_stop_signal{0};
std::atomic<int> g_abandon_signal{0};
static_assert(std::atomic<int>::is_always_lock_free);

extern "C" void OnStopSignal(int sig) {
  if (g_stop_signal.load() == 0) {
    g_stop_signal.store(sig);
    return;
  }
  g_abandon_signal.store(sig);
  ::signal(SIGINT, SIG_DFL);
  ::signal(SIGTERM, SIG_DFL);
}

const char* SignalName(int sig) { return sig == SIGTERM ? "SIGTERM" : "SIGINT"; }

class StopSignals {
 public:
  explicit StopSignals(bool install) : installed_(install) {
    g_stop_signal.store(0);
    g_abandon_signal.store(0);
    if (!installed_) return;
    struct sigaction sa {};
    sa.sa_handler = OnStopSignal;
    sigemptyset(&sa.sa_mask);
    ::sigaction(SIGINT, &sa, &old_int_);
    ::sigaction(SIGTERM, &sa, &old_term_);
  }
  ~StopSignals() {
    if (!installed_) return;
    ::sigaction(SIGINT, &old_int_, nullptr);
    ::sigaction(SIGTERM, &old_term_, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  bool installed_;
  struct sigaction old_int_ {
  }, old_term_{};
};

}  // namespace

json CollectRunMeta() {
  const std::string src = ShellQuote(std::string(build::SourceDir()));
  json git = {{"commit", nullptr}, {"dirty", nullptr}};
  if (const auto head = CommandOutput("git -C " + src + " rev-parse HEAD 2>/dev/null")) {
    git["commit"] = Trim(*head);
    if (const auto status = CommandOutput("git -C " + src +
                                          " status --porcelain --untracked-files=no 2>/dev/null")) {
      git["dirty"] = !Trim(*status).empty();
    }
  } else if (const std::string configured(build::ConfiguredCommit()); configured != "unknown") {
    // no source tree to ask: the commit the build was configured at (modified or not unknown)
    git["commit"] = configured;
  }
  char host[256] = {};
  json host_name = nullptr;
  if (::gethostname(host, sizeof host - 1) == 0) host_name = std::string(host);
  return json{{"adaptbench_version", std::string(build::Version())},
              {"schema_version", kSchemaVersion},
              {"git", git},
              {"compiler", std::string(build::Compiler())},
              {"cxx_flags", Trim(std::string(build::CxxFlags()))},
              {"build_type", std::string(build::BuildType())},
              {"host", host_name},
              {"cpu", CpuModel()},
              {"hardware_threads", std::thread::hardware_concurrency()}};
}

CellDocument MakeCellDocument(const SweepCell& cell, const CellOutcome& outcome,
                              const json& run_meta, const std::string& start_time, double wall_s) {
  CellDocument doc;
  doc.id = cell.spec.id;
  doc.labels = {cell.labels.robot, cell.labels.method, cell.labels.load, cell.labels.noise};
  doc.seed = cell.seed;
  doc.config = cell.spec.config;
  doc.status = ToString(outcome.status);
  if (outcome.status != CellStatus::kOk) doc.error = outcome.error;
  doc.metrics = outcome.metrics;
  doc.series = outcome.series;
  doc.snapshots = outcome.snapshots;
  doc.filmstrip = outcome.filmstrip;
  doc.timing = outcome.timing;
  doc.costs = outcome.costs;
  doc.meta = run_meta;
  doc.meta["start_time"] = start_time;
  doc.meta["duration_s"] = wall_s;
  return doc;
}

SweepResult RunSweep(const Sweep& sweep, const CellRunner& runner, const SweepOptions& options) {
  const Clock::time_point t_run = Clock::now();
  CheckOutDir(options.out_dir);
  const SweepGrid& grid = sweep.cells;
  const std::size_t n = ShardSize(grid.size(), options.shard);
  const fs::path cells_dir = options.out_dir / "cells";
  fs::create_directories(cells_dir);
  const DirLock dir_lock(options.out_dir);
  RemoveStaleTemps(options.out_dir);
  RemoveStaleTemps(cells_dir);
  // what the cells already there cost, read before --overwrite removes them
  const std::unordered_map<std::string, double> recorded = RecordedCosts(CellFiles(cells_dir));
  ClaimOutDir(options.out_dir, options);

  // keep the finished cells of an earlier run of this configuration, set the others aside
  SweepResult result;
  result.total = static_cast<int>(n);
  if (options.resume) {
    result.set_aside = SetAsideForeignCells(options.out_dir, grid, &result.set_aside_dir);
  }
  std::set<std::string> present;
  if (options.resume) {
    for (const fs::path& f : CellFiles(cells_dir)) present.insert(f.stem().string());
  }
  std::vector<std::unique_ptr<CellDocument>> docs(n);
  std::vector<char> finished(n, 0);
  std::vector<std::size_t> todo;  // positions in the shard
  std::vector<CellCost> costs(n);
  std::vector<double> combination_cost(grid.combinations(), -1.0);
  const CellCostModel& model = options.cost_model;
  std::vector<char> not_applicable(n, 0);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = ShardCellIndex(options.shard, k);
    if (!grid.NotApplicable(i).empty()) {
      not_applicable[k] = 1;  // planned, never run (sweep.json and summary.json list it)
      --result.total;
      continue;
    }
    const std::string id = grid.Id(i);
    // what the cell is expected to cost: once per configuration but the seed
    double& estimate = combination_cost[grid.CombinationOf(i)];
    if (estimate < 0.0) {
      const json config = grid[grid.CombinationOf(i) * grid.seeds().size()].spec.config;
      estimate = model ? model(config) : EstimateCellCost(config);
    }
    const SweepGrid::Position p = grid.At(i);
    costs[k].estimate = estimate;
    costs[k].group = static_cast<int>(p.robot * grid.methods().size() + p.method);
    if (const auto it = recorded.find(id); it != recorded.end()) costs[k].recorded = it->second;
    std::optional<CellDocument> kept;
    if (present.count(id) > 0) {
      bool mismatched = false;
      const fs::path file = cells_dir / (id + ".json");
      kept = ReadFinishedCell(file, grid[i], &mismatched);
      if (mismatched) {
        // an edited cell: kept for inspection, out of cells/, and run again
        result.set_aside_dir = options.out_dir / "set_aside";
        fs::create_directories(result.set_aside_dir);
        fs::rename(file, result.set_aside_dir / file.filename());
        const fs::path series = cells_dir / results::SeriesFileName(id);
        std::error_code ec;
        if (fs::exists(series, ec)) fs::rename(series, result.set_aside_dir / series.filename());
        ++result.set_aside;
        result.set_aside_mismatched.push_back(id);
      }
    }
    if (kept) {
      docs[k] = std::make_unique<CellDocument>(std::move(*kept));
      finished[k] = 1;
      ++result.resumed;
    } else {
      todo.push_back(k);
    }
  }
  // the result store agrees with cells/ (a killed run may have left a file without its row)
  results::RepairStore(options.out_dir);
  results::ResultStore store(options.out_dir);

  // longest expected first
  const std::vector<double> expected = ExpectedCosts(costs);
  std::vector<double> todo_cost(todo.size());
  double queued_cost = 0.0;
  for (std::size_t j = 0; j < todo.size(); ++j) {
    todo_cost[j] = expected[todo[j]];
    queued_cost += todo_cost[j];
  }
  std::vector<std::size_t> order(todo.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  if (options.longest_first) order = LongestFirst(todo_cost);

  // sweep.json: what this directory holds
  const json run_meta = CollectRunMeta();
  results::SweepIndex index;
  index.adaptbench_version = run_meta.at("adaptbench_version");
  index.file = sweep.file;
  index.sweep_id = sweep.id;
  index.sweep = sweep.resolved;
  index.shard = {{"index", options.shard.index}, {"count", options.shard.count}};
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = ShardCellIndex(options.shard, k);
    if (!grid.NotApplicable(i).empty())
      index.not_applicable.push_back(NotApplicableEntry(grid.Cell(i, false)));
  }
  result.not_applicable = static_cast<int>(index.not_applicable.size());
  if (result.not_applicable > 0 && options.progress != nullptr &&
      options.progress_mode != ProgressMode::kOff) {
    std::fprintf(options.progress,
                 "sweep: %d cells not applicable (the method does not apply to the load): "
                 "planned, not run\n",
                 result.not_applicable);
  }
  index.start_time = NowIso8601();
  index.meta = run_meta;
  WriteSweepIndex(options.out_dir / "sweep.json", index, grid, options.shard);

  // the pool: each worker takes the next cell until none is left or a write failed
  int jobs =
      options.jobs > 0 ? options.jobs : static_cast<int>(std::thread::hardware_concurrency());
  jobs = std::clamp(jobs, 1, std::max(1, static_cast<int>(todo.size())));
  Progress progress(options.progress, options.progress_mode, result.total, result.resumed,
                    queued_cost, jobs);
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex error_mu;
  std::exception_ptr error;
  // what the workers record (cell files, docs, counts), and whether a second signal abandoned
  // the run: then no cell is recorded any more
  std::mutex state_mu;
  bool abandoned = false;
  double ran_cpu_s = 0.0;
  int ran = 0;
  const StopSignals signals(options.handle_signals);
  auto stop_requested = [&] {
    return g_stop_signal.load() != 0 ||
           (options.stop_request != nullptr && options.stop_request->load());
  };
  std::atomic<int> running{jobs};
  auto worker = [&](int slot) {
    while (!stop.load() && !stop_requested()) {
      const std::size_t q = next.fetch_add(1);
      if (q >= order.size()) break;
      const std::size_t k = todo[order[q]];
      const SweepCell cell = grid[ShardCellIndex(options.shard, k)];
      try {
        progress.CellStarted(slot, todo_cost[order[q]]);
        const std::string start = NowIso8601();
        const Clock::time_point t0 = Clock::now();
        const CellOutcome outcome = RunOneCell(runner, cell);
        const double wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
        auto doc = std::make_unique<CellDocument>(
            MakeCellDocument(cell, outcome, run_meta, start, wall_s));
        {
          const std::lock_guard lock(state_mu);
          if (abandoned) break;  // the summary is written: the cell stays to run
          // the series file, the cell file, then the cell's row in the store
          results::WriteCellFiles(cells_dir, doc.get());
          store.Put(*doc);
          docs[k] = std::move(doc);
          finished[k] = 1;
          ran_cpu_s += CellCpuSeconds(outcome, wall_s);
          ++ran;
        }
        progress.CellDone(slot, cell, outcome.status, outcome.error, wall_s);
      } catch (...) {
        const std::lock_guard lock(error_mu);
        if (!error) error = std::current_exception();
        stop.store(true);
      }
    }
    running.fetch_sub(1);
  };
  // the summary over seeds of the cells that finished, and sweep.json with the cells not run
  auto write_results = [&] {
    result.jobs = jobs;
    result.ran = ran;
    result.ran_cpu_s = ran_cpu_s;
    result.wall_s = std::chrono::duration<double>(Clock::now() - t_run).count();
    if (ran > 0 && result.wall_s > 0.0) {
      result.parallel_efficiency = ran_cpu_s / (result.wall_s * jobs);
    }
    std::vector<CellDocument> done;
    for (std::size_t k = 0; k < n; ++k) {
      if (not_applicable[k]) continue;
      if (finished[k]) {
        done.push_back(std::move(*docs[k]));
        docs[k].reset();
      } else {
        ++result.not_run;
        // sweep.json says which cells are still to run, so that readers tell them from lost
        // ones
        index.not_run.push_back(grid.Id(ShardCellIndex(options.shard, k)));
      }
    }
    for (const CellDocument& doc : done) Tally(doc, &result);
    index.run = {
        {"jobs", jobs},
        {"cells_run", ran},
        {"cpu_s", ran_cpu_s},
        {"wall_s", result.wall_s},
        {"parallel_efficiency", ran > 0 ? json(result.parallel_efficiency) : json(nullptr)},
        {"end_time", NowIso8601()}};
    if (!result.set_aside_mismatched.empty()) {
      index.run["set_aside"] = result.set_aside_mismatched;
    }
    if (result.interrupted_by != 0) {
      index.run["interrupted"] = {
          {"signal",
           result.interrupted_by > 0 ? json(SignalName(result.interrupted_by)) : json(nullptr)},
          {"abandoned", result.abandoned}};
    }
    WriteSweepIndex(options.out_dir / "sweep.json", index, grid, options.shard);
    results::SummaryDocument summary = results::Summarize(done, sweep.name, sweep.id);
    summary.not_applicable = results::NotApplicableGroups(index.not_applicable);
    WriteFileAtomic(options.out_dir / "summary.json", Pretty(summary.ToJson()));
  };
  std::vector<std::jthread> threads;
  for (int t = 0; t < jobs; ++t) threads.emplace_back(worker, t);
  // a second signal abandons the running cells: what finished is written, then the process ends
  while (running.load() > 0) {
    if (g_abandon_signal.load() != 0) {
      {
        const std::lock_guard lock(state_mu);
        abandoned = true;
      }
      progress.Finish();
      result.interrupted_by = g_stop_signal.load();
      result.abandoned = running.load();
      write_results();
      if (options.on_abandon) options.on_abandon(result);
      std::fflush(nullptr);
      std::_Exit(128 + result.interrupted_by);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  for (std::jthread& t : threads) t.join();
  progress.Finish();
  if (error) std::rethrow_exception(error);
  if (stop_requested()) {
    result.interrupted_by = g_stop_signal.load() != 0 ? g_stop_signal.load() : -1;
  }
  write_results();
  return result;
}

SweepResult RunSweepFile(const fs::path& sweep_file, const MethodRegistry& registry,
                         const SweepResolvers& resolvers, const fs::path& assets_dir,
                         const CellRunner& runner, const SweepOptions& options) {
  const Sweep sweep = LoadSweepFile(sweep_file, registry, resolvers, assets_dir);
  CheckOutDir(options.out_dir);
  return RunSweep(sweep, runner, options);
}

// merge: the merged result store, built from the inputs' stores (their rows copied, the cell
// files not read again); each input gives the cells the merge kept from it
template <typename KeptCells>
void MergeCellStores(const std::vector<fs::path>& inputs, const std::vector<std::string>& order,
                     const KeptCells& cells, const fs::path& out) {
  std::vector<results::StoreSource> sources;
  for (const fs::path& dir : inputs) sources.push_back({dir, {}});
  results::StoreSource unmatched;  // (none expected) rows made from the documents
  for (const std::string& id : order) {
    const auto& k = cells.at(id);
    const fs::path from = k.file.parent_path().lexically_normal();
    const auto source = std::find_if(sources.begin(), sources.end(), [&](const auto& s) {
      return (s.dir / "cells").lexically_normal() == from;
    });
    (source != sources.end() ? source->cells : unmatched.cells).push_back(&k.doc);
  }
  if (!unmatched.cells.empty()) sources.push_back(std::move(unmatched));
  results::MergeStores(out, sources);
}

SweepResult MergeResults(const std::vector<fs::path>& inputs, const fs::path& out,
                         const MergeOptions& options) {
  if (inputs.empty()) throw ConfigError("", "", "merge needs at least one result directory");
  CheckOutDir(out);
  CheckMergeOut(inputs, out, options);
  struct Kept {
    CellDocument doc;
    std::string text;
    fs::path file;
    std::string sweep_id;
  };
  std::map<std::string, Kept> cells;
  std::vector<std::string> order;       // ids in merged grid order
  std::map<std::string, int> position;  // id -> position in `order`
  json grid = json::array(), merged_from = json::array(), not_applicable = json::array();
  std::set<std::string> not_applicable_ids;
  std::set<std::string> sweep_ids;
  json first_sweep, first_name;
  SweepResult result;
  std::map<int, std::set<int>> shards;  // shard count -> indices given
  fs::path first_index;
  json first_file;  // the sweep file the first input ran

  for (const fs::path& dir : inputs) {
    // the directory's sweep.json and the cells it lists
    results::ReadOptions read;
    read.require_summary = false;
    read.listed_only = true;
    read.missing_hint =
        ": the run of " + dir.string() + " did not finish (run it again with " + "--resume)";
    results::ResultDir in = results::ReadResultDir(dir, read);
    const results::SweepIndex& sweep = *in.index;
    const std::string sweep_id =
        sweep.sweep_id.is_string() ? sweep.sweep_id.get<std::string>() : std::string();
    sweep_ids.insert(sweep_id);
    if (first_sweep.is_null()) {
      first_sweep = sweep.sweep;
      if (first_sweep.is_object()) first_name = first_sweep.value("name", json());
    }
    merged_from.push_back(
        {{"dir", dir.string()}, {"sweep_id", sweep.sweep_id}, {"shard", sweep.shard}});
    for (fs::path& f : in.foreign) result.foreign.push_back(std::move(f));
    if (first_index.empty()) {
      first_index = dir / "sweep.json";
      first_file = sweep.file;
    }
    const json& sh = sweep.shard;
    if (sh.is_object() && sh.value("count", json()).is_number_integer() &&
        sh.value("index", json()).is_number_integer()) {
      shards[sh["count"].get<int>()].insert(sh["index"].get<int>());
    } else {
      shards[1].insert(0);
    }
    for (const json& g : sweep.grid) {
      const std::string id = g.at("id").get<std::string>();
      if (position.emplace(id, static_cast<int>(grid.size())).second) grid.push_back(g);
    }
    for (const json& na : sweep.not_applicable) {
      if (not_applicable_ids.insert(na.at("id").get<std::string>()).second) {
        not_applicable.push_back(na);
      }
    }
    for (results::CellFile& cell : in.cells) {
      const std::string id = cell.doc.id;
      const fs::path file = cell.file;
      std::error_code ec;
      if (ConfigId(cell.doc.config) != id) {
        throw ConfigError(file.string(), "/config",
                          "not the configuration of cell " + id + " (its hash differs)");
      }
      for (const std::string& rel : cell.doc.SnapshotFiles(file.string())) {
        if (!fs::is_regular_file(dir / rel, ec)) {
          throw ConfigError(file.string(), "/snapshots",
                            "lists " + rel + ", which is missing from " + dir.string());
        }
      }
      Kept k{std::move(cell.doc), ReadTextFile(file), file, sweep_id};
      auto it = cells.find(id);
      if (it == cells.end()) {
        cells.emplace(id, std::move(k));
        continue;
      }
      // a cell twice: a finished copy wins over a failed one, finished copies must agree
      Kept& have = it->second;
      const bool have_failed = have.doc.status == "failed";
      const bool new_failed = k.doc.status == "failed";
      if (have_failed && !new_failed) {
        have = std::move(k);
      } else if (!have_failed && !new_failed &&
                 (have.doc.status != k.doc.status || have.doc.metrics != k.doc.metrics ||
                  !results::SameSeries(have.file, have.doc, k.file, k.doc))) {
        throw ConfigError(k.file.string(), "",
                          "conflicts with " + have.file.string() +
                              ": the same cell with different results (sweeps " +
                              (have.sweep_id.empty() ? "?" : have.sweep_id) + " and " +
                              (k.sweep_id.empty() ? "?" : k.sweep_id) + ")");
      }
    }
  }
  // the cells of one group must have one configuration (but the seed): else their seeds would
  // average different experiments in one summary group
  std::map<std::string, const Kept*> by_group;
  for (const auto& [id, k] : cells) {
    const results::CellLabels& l = k.doc.labels;
    const std::string key = l.robot + "\n" + l.method + "\n" + l.load + "\n" + l.noise;
    const auto [it, inserted] = by_group.emplace(key, &k);
    if (inserted) continue;
    json a = it->second->doc.config, b = k.doc.config;
    if (a.is_object()) a.erase("seed");
    if (b.is_object()) b.erase("seed");
    if (a == b) continue;
    const json patch = json::diff(a, b);
    const std::string where = patch.empty() ? std::string() : patch[0].value("path", std::string());
    const json there = where.empty() ? json() : a.value(json::json_pointer(where), json());
    const json here = where.empty() ? json() : b.value(json::json_pointer(where), json());
    throw ConfigError(k.file.string(), "/config" + where,
                      "is " + here.dump() + " here and " + there.dump() + " in " +
                          it->second->file.string() + ", a cell of the same group (" + l.robot +
                          ", " + l.method + ", " + l.load + ", " + l.noise +
                          "): the inputs ran different configurations, which one summary would "
                          "average; merge only results of one configuration");
  }
  // missing shards of one sweep: refused, or with --partial their cells listed as not run
  std::vector<json> missing_grid;
  MissingShards(shards, first_index, first_file, sweep_ids, options, grid, &result, &missing_grid);
  // two different configurations under the same labels and seed would mix in one summary group
  std::map<std::string, const Kept*> by_labels;
  for (const auto& [id, k] : cells) {
    const results::CellLabels& l = k.doc.labels;
    const std::string key = l.robot + "\n" + l.method + "\n" + l.load + "\n" + l.noise + "\n" +
                            std::to_string(k.doc.seed);
    const auto [it, inserted] = by_labels.emplace(key, &k);
    if (!inserted) {
      const json patch = json::diff(it->second->doc.config, k.doc.config);
      const std::string where =
          patch.empty() ? std::string("?") : patch[0].value("path", std::string("?"));
      throw ConfigError(k.file.string(), "",
                        "has the labels and seed of " + it->second->file.string() +
                            " but another configuration (first difference at config" + where +
                            "); the summary could not tell them apart");
    }
  }
  for (const auto& [id, k] : cells) {
    if (position.count(id) == 0) {
      position.emplace(id, static_cast<int>(grid.size()));
      grid.push_back({{"id", id}});
    }
    order.push_back(id);
  }
  std::vector<std::string> missing_ids;
  for (json& g : missing_grid) {
    const std::string id = g.at("id").get<std::string>();
    if (g.contains("not_applicable")) {
      if (not_applicable_ids.insert(id).second) {
        json na = g;
        na["reason"] = na["not_applicable"];
        na.erase("not_applicable");
        not_applicable.push_back(std::move(na));
      }
    } else {
      missing_ids.push_back(id);
    }
    if (position.emplace(id, static_cast<int>(grid.size())).second) grid.push_back(std::move(g));
  }
  // shards list their own cells of one grid: the union in grid order, as one run would list it
  if (sweep_ids.size() == 1 && !sweep_ids.begin()->empty() &&
      std::all_of(grid.begin(), grid.end(),
                  [](const json& g) { return g.contains("index") && g["index"].is_number(); })) {
    std::stable_sort(grid.begin(), grid.end(), [](const json& a, const json& b) {
      return a["index"].get<std::size_t>() < b["index"].get<std::size_t>();
    });
    for (std::size_t i = 0; i < grid.size(); ++i) {
      position[grid[i].at("id").get<std::string>()] = static_cast<int>(i);
    }
  }
  std::sort(order.begin(), order.end(),
            [&](const std::string& a, const std::string& b) { return position[a] < position[b]; });

  // write the union
  const bool one_sweep = sweep_ids.size() == 1 && !sweep_ids.begin()->empty();
  const fs::path cells_dir = out / "cells";
  fs::create_directories(cells_dir);
  const DirLock dir_lock(out);
  RemoveStaleTemps(out);
  RemoveStaleTemps(cells_dir);
  if (options.overwrite) ClearResults(out);
  std::vector<CellDocument> docs;
  results::SweepIndex index;
  for (const std::string& id : order) {
    const Kept& k = cells.at(id);
    // the cell's snapshots go along (files first, so that a listed file is always present)
    const fs::path from = k.file.parent_path().parent_path();
    for (const std::string& rel : k.doc.SnapshotFiles(k.file.string())) {
      std::error_code ec;
      if (fs::exists(out / rel, ec) && fs::equivalent(from / rel, out / rel, ec)) continue;
      fs::create_directories((out / rel).parent_path());
      WriteFileAtomic(out / rel, ReadTextFile(from / rel));
    }
    results::CopyCellFiles(k.file, k.doc, cells_dir);
    docs.push_back(k.doc);
    index.cells.push_back(id);
    Tally(k.doc, &result);
  }
  // the cells of missing shards (--partial): listed, still to run
  std::sort(missing_ids.begin(), missing_ids.end(),
            [&](const std::string& a, const std::string& b) { return position[a] < position[b]; });
  for (const std::string& id : missing_ids) {
    index.cells.push_back(id);
    index.not_run.push_back(id);
  }
  result.not_run = static_cast<int>(missing_ids.size());
  result.total = static_cast<int>(docs.size());
  const json sweep_id = one_sweep ? json(*sweep_ids.begin()) : json(nullptr);
  const json name = one_sweep ? first_name : json(nullptr);
  index.adaptbench_version = std::string(build::Version());
  index.sweep_id = sweep_id;
  index.sweep = one_sweep ? first_sweep : json(nullptr);
  index.grid = grid;
  index.merged_from = merged_from;
  // cells not applicable in one input and run in another (another build's method) are run ones
  for (const json& na : not_applicable) {
    if (cells.count(na.at("id").get<std::string>()) == 0) index.not_applicable.push_back(na);
  }
  result.not_applicable = static_cast<int>(index.not_applicable.size());
  MergeCellStores(inputs, order, cells, out);
  WriteFileAtomic(out / "sweep.json", Pretty(index.ToJson()));
  results::SummaryDocument summary = results::Summarize(docs, name, sweep_id);
  summary.not_applicable = results::NotApplicableGroups(index.not_applicable);
  WriteFileAtomic(out / "summary.json", Pretty(summary.ToJson()));
  return result;
}

}  // namespace adb::harness
