#include "learn/learn_command.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <numeric>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "common/args.h"
#include "common/config_error.h"
#include "common/json_io.h"
#include "common/rng.h"
#include "learn/lwpr.h"
#include "learn/spgp.h"

namespace adb::learn {
namespace {

constexpr const char* kUsage =
    "usage: adaptbench learn --train TRAIN.csv --test TEST.csv --inputs N [--learner lwpr|spgp]\n"
    "                        [--config CONFIG.json] [--epochs E] [--seed S] [--save model.json]\n"
    "Trains a learner on TRAIN.csv (first N columns inputs, the rest outputs; optional header\n"
    "line) and prints test nMSE and timings as JSON.\n"
    "  --learner lwpr  LWPR (the default), incremental: E epochs (default 1) in an order\n"
    "                  shuffled by seed S (default 0); --config takes an LWPR config\n"
    "  --learner spgp  the sparse GP SPGP / FITC, batch: --config takes an SPGP config,\n"
    "                  --seed S overrides its \"seed\", --epochs is rejected\n";

struct Options {
  std::string train, test, config, save;
  std::string learner = "lwpr";
  int inputs = -1;
  long epochs = 1;
  bool epochs_given = false;
  unsigned long long seed = 0;
  bool seed_given = false;
};

// a whole-string integer, or a ConfigError naming the flag
long long ParseInteger(const std::string& flag, const std::string& text, long long lo,
                       long long hi) {
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno != 0 || v < lo || v > hi) {
    throw ConfigError("", flag,
                      "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                          "], got '" + text + "'");
  }
  return v;
}

Options ParseOptions(std::span<const std::string> args, bool* help) {
  Options o;
  *help = false;
  ArgReader a(args, "learn");
  std::set<std::string> seen;
  while (a.Next()) {
    if (a.Is("--help", "-h")) {
      *help = true;
      return o;
    }
    if (a.arg().rfind("--", 0) != 0) throw ConfigError("", a.arg(), "unexpected argument");
    // a flag given twice: which one was meant is unknowable
    const std::string flag = a.arg().substr(0, a.arg().find('='));
    if (!seen.insert(flag).second) throw ConfigError("", flag, "given more than once");
    if (a.Is("--train")) {
      o.train = a.Value();
    } else if (a.Is("--test")) {
      o.test = a.Value();
    } else if (a.Is("--config")) {
      o.config = a.Value();
    } else if (a.Is("--save")) {
      o.save = a.Value();
      if (o.save.empty()) throw ConfigError("", "--save", "must be a file name, got ''");
    } else if (a.Is("--inputs")) {
      o.inputs = static_cast<int>(ParseInteger(a.arg(), a.Value(), 1, 100000));
    } else if (a.Is("--learner")) {
      o.learner = a.Value();
      if (o.learner != "lwpr" && o.learner != "spgp") {
        throw ConfigError("", "--learner", "must be lwpr or spgp, got '" + o.learner + "'");
      }
    } else if (a.Is("--epochs")) {
      o.epochs = static_cast<long>(ParseInteger(a.arg(), a.Value(), 1, 1000000));
      o.epochs_given = true;
    } else if (a.Is("--seed")) {
      o.seed = static_cast<unsigned long long>(
          ParseInteger(a.arg(), a.Value(), 0, 9223372036854775807LL));
      o.seed_given = true;
    } else {
      throw ConfigError("", a.arg(),
                        "unknown flag; allowed: --train --test --inputs --learner --config "
                        "--epochs --seed --save");
    }
  }
  if (o.train.empty()) throw ConfigError("", "--train", "is required");
  if (o.test.empty()) throw ConfigError("", "--test", "is required");
  if (o.inputs < 0) throw ConfigError("", "--inputs", "is required");
  if (!o.save.empty()) {
    // the model is written after training: its directory must exist and be writable now
    const std::filesystem::path save(o.save);
    const std::filesystem::path dir = save.has_parent_path() ? save.parent_path() : ".";
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec)) {
      throw ConfigError("", "--save", "no directory " + dir.string() + " to write " + o.save);
    }
    if (std::filesystem::is_directory(save, ec)) {
      throw ConfigError("", "--save", o.save + " is a directory, expected a file name");
    }
    if (::access(dir.c_str(), W_OK) != 0) {
      throw ConfigError("", "--save", "cannot write into " + dir.string());
    }
  }
  if (o.learner == "spgp" && o.epochs_given) {
    throw ConfigError("", "--epochs",
                      "does not apply to --learner spgp (a batch learner; set \"iterations\" in "
                      "its --config instead)");
  }
  return o;
}

// the largest magnitude of a data value: the nMSE sums squares of the data
constexpr double kMaxValue = 1e150;

// a finite decimal number spanning the whole cell (surrounding blanks allowed), or nothing
// (hexadecimal, inf and nan are not data)
std::optional<double> ParseCell(const std::string& cell) {
  std::size_t b = 0, e = cell.size();
  while (b < e && (cell[b] == ' ' || cell[b] == '\t')) ++b;
  while (e > b && (cell[e - 1] == ' ' || cell[e - 1] == '\t' || cell[e - 1] == '\r')) --e;
  if (b == e) return std::nullopt;
  const std::string t = cell.substr(b, e - b);
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (*end != '\0' || errno == ERANGE || !std::isfinite(v)) return std::nullopt;
  if (t.find_first_of("xXpP") != std::string::npos) return std::nullopt;
  return v;
}

std::vector<std::string> SplitCells(const std::string& line) {
  std::vector<std::string> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    cells.push_back(
        line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return cells;
}

// rows of a numeric CSV with exactly `cols` columns (> n_in), as one column per sample
struct Table {
  Eigen::MatrixXd x, y;
};

Table ReadCsv(const std::string& path, int n_in, int expected_cols) {
  const std::string text = ReadTextFile(path);
  std::vector<double> values;
  int cols = expected_cols;
  long rows = 0;
  std::size_t pos = 0;
  long line_no = 0;
  while (pos < text.size()) {
    std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) nl = text.size();
    std::string line = text.substr(pos, nl - pos);
    pos = nl + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;  // blank line
    const std::vector<std::string> cells = SplitCells(line);
    std::vector<std::optional<double>> parsed;
    parsed.reserve(cells.size());
    bool any_numeric = false;
    for (const std::string& c : cells) {
      parsed.push_back(ParseCell(c));
      any_numeric = any_numeric || parsed.back().has_value();
    }
    // a first line without numbers is a header
    if (rows == 0 && values.empty() && !any_numeric && line_no == 1) {
      if (cols < 0) cols = static_cast<int>(cells.size());
      continue;
    }
    if (cols < 0) cols = static_cast<int>(cells.size());
    const std::string where = "line " + std::to_string(line_no);
    if (static_cast<int>(cells.size()) != cols) {
      throw ConfigError(path, where,
                        "has " + std::to_string(cells.size()) + " columns, expected " +
                            std::to_string(cols) + " (ragged rows)");
    }
    for (std::size_t k = 0; k < cells.size(); ++k) {
      if (!parsed[k]) {
        throw ConfigError(path, where + ", column " + std::to_string(k + 1),
                          "not a finite number: '" + cells[k] + "'" +
                              " (decimal digits; no hexadecimal, inf or nan)");
      }
      if (std::abs(*parsed[k]) > kMaxValue) {
        throw ConfigError(path, where + ", column " + std::to_string(k + 1),
                          "'" + cells[k] + "' is beyond +-1e150 (its square would overflow)");
      }
      values.push_back(*parsed[k]);
    }
    ++rows;
  }
  if (rows == 0) throw ConfigError(path, "", "has no data rows");
  if (cols <= n_in) {
    throw ConfigError(path, "line 1",
                      "has " + std::to_string(cols) + " columns; --inputs " + std::to_string(n_in) +
                          " needs at least " + std::to_string(n_in + 1) +
                          " (inputs, then outputs)");
  }
  Eigen::Map<const Eigen::MatrixXd> all(values.data(), cols, rows);
  return Table{all.topRows(n_in), all.bottomRows(cols - n_in)};
}

// per-row standard deviation, 1 where a row is constant
Eigen::VectorXd Scales(const Eigen::MatrixXd& m) {
  const Eigen::VectorXd mean = m.rowwise().mean();
  Eigen::VectorXd sd = (m.colwise() - mean).cwiseAbs2().rowwise().mean().cwiseSqrt();
  for (Eigen::Index i = 0; i < sd.size(); ++i) {
    if (!(sd(i) > 0.0) || !std::isfinite(sd(i))) sd(i) = 1.0;
  }
  return sd;
}

// the report fields every learner shares: nmse per output (null for a constant test target)
// and the sizes
void AddCommonReport(const Options& o, const Table& train, const Table& test,
                     const Eigen::VectorXd& squared_error, nlohmann::json* out) {
  const double n_test = static_cast<double>(test.x.cols());
  const Eigen::VectorXd mean = test.y.rowwise().mean();
  const Eigen::VectorXd var = (test.y.colwise() - mean).cwiseAbs2().rowwise().mean();
  (*out)["nmse"] = nlohmann::json::array();
  for (Eigen::Index k = 0; k < squared_error.size(); ++k) {
    const double mse = squared_error(k) / n_test;
    if (var(k) > 0.0) {
      (*out)["nmse"].push_back(mse / var(k));
    } else {
      (*out)["nmse"].push_back(nullptr);
    }
  }
  (*out)["n_train"] = train.x.cols();
  (*out)["n_test"] = test.x.cols();
  (*out)["n_in"] = o.inputs;
  (*out)["n_out"] = train.y.rows();
}

// LWPR: incremental training over seeded shuffled epochs, then the test rows
nlohmann::json RunLwpr(const Options& o, const Table& train, const Table& test) {
  const int n_out = static_cast<int>(train.y.rows());
  // the configuration, with data-derived normalisation unless it sets its own
  nlohmann::json jc = nlohmann::json::object();
  if (!o.config.empty()) jc = ReadJsonFile(o.config);
  LwprConfig cfg = ParseLwprConfig(jc, o.inputs, n_out, o.config, "");
  if (!jc.is_object() || !jc.contains("norm_in")) cfg.norm_in = Scales(train.x);
  if (!jc.is_object() || !jc.contains("norm_out")) cfg.norm_out = Scales(train.y);
  ValidateLwprConfig(cfg, o.config, "");
  // train in a seeded shuffled order
  LwprModel model(cfg);
  LwprWorkspace ws(model);
  std::vector<long> order(static_cast<std::size_t>(train.x.cols()));
  std::iota(order.begin(), order.end(), 0L);
  Rng rng(o.seed, "learn_order");
  long updates = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (long e = 0; e < o.epochs; ++e) {
    Shuffle(order.begin(), order.end(), &rng);
    for (long i : order) {
      Update(cfg, &model, &ws, train.x.col(i), train.y.col(i));
      ++updates;
    }
  }
  const auto t1 = std::chrono::steady_clock::now();
  // predict the test rows
  Eigen::VectorXd yp(n_out);
  Eigen::VectorXd se = Eigen::VectorXd::Zero(n_out);
  for (Eigen::Index i = 0; i < test.x.cols(); ++i) {
    Predict(model, &ws, test.x.col(i), yp);
    se += (yp - test.y.col(i)).cwiseAbs2();
  }
  const auto t2 = std::chrono::steady_clock::now();
  if (!o.save.empty()) SaveLwprModel(model, o.save);
  // report
  nlohmann::json out;
  out["learner"] = "lwpr";
  AddCommonReport(o, train, test, se, &out);
  out["fields"] = nlohmann::json::array();
  for (int k = 0; k < n_out; ++k) out["fields"].push_back(model.n_rf(k));
  const double train_s = std::chrono::duration<double>(t1 - t0).count();
  const double test_s = std::chrono::duration<double>(t2 - t1).count();
  out["updates"] = updates;
  out["wall_s"] = std::chrono::duration<double>(t2 - t0).count();
  out["us_per_update"] = updates > 0 ? 1e6 * train_s / static_cast<double>(updates) : 0.0;
  out["us_per_predict"] = 1e6 * test_s / static_cast<double>(test.x.cols());
  return out;
}

// SPGP: batch training, then the test rows with the mean, then again with mean and stddev
nlohmann::json RunSpgp(const Options& o, const Table& train, const Table& test) {
  const int n_out = static_cast<int>(train.y.rows());
  nlohmann::json jc = nlohmann::json::object();
  if (!o.config.empty()) jc = ReadJsonFile(o.config);
  SpgpConfig cfg = ParseSpgpConfig(jc, o.config, "");
  if (o.seed_given) cfg.seed = o.seed;
  // train
  const auto t0 = std::chrono::steady_clock::now();
  const SpgpModel model = TrainSpgp(cfg, train.x, train.y);
  const auto t1 = std::chrono::steady_clock::now();
  // predict the test rows: the mean only, then the mean and the standard deviation
  SpgpWorkspace ws(model);
  Eigen::VectorXd yp(n_out), sd(n_out);
  Eigen::VectorXd se = Eigen::VectorXd::Zero(n_out);
  for (Eigen::Index i = 0; i < test.x.cols(); ++i) {
    Predict(model, &ws, test.x.col(i), yp);
    se += (yp - test.y.col(i)).cwiseAbs2();
  }
  const auto t2 = std::chrono::steady_clock::now();
  double sd_sum = 0.0;
  for (Eigen::Index i = 0; i < test.x.cols(); ++i) {
    Predict(model, &ws, test.x.col(i), yp, sd);
    sd_sum += sd.sum();
  }
  const auto t3 = std::chrono::steady_clock::now();
  if (!o.save.empty()) SaveSpgpModel(model, o.save);
  // report
  const double n_test = static_cast<double>(test.x.cols());
  nlohmann::json out;
  out["learner"] = "spgp";
  AddCommonReport(o, train, test, se, &out);
  out["log_marginal_likelihood"] = nlohmann::json::array();
  out["iterations"] = nlohmann::json::array();
  out["stop"] = nlohmann::json::array();
  for (const SpgpOutputModel& m : model.out) {
    out["log_marginal_likelihood"].push_back(m.fit.log_marginal_likelihood);
    out["iterations"].push_back(m.fit.iterations);
    out["stop"].push_back(m.fit.stop);
  }
  out["mean_stddev"] = sd_sum / (n_test * n_out);
  out["n_pseudo"] = model.n_pseudo();
  out["train_s"] = std::chrono::duration<double>(t1 - t0).count();
  out["wall_s"] = std::chrono::duration<double>(t2 - t0).count();
  out["us_per_predict"] = 1e6 * std::chrono::duration<double>(t2 - t1).count() / n_test;
  out["us_per_predict_stddev"] = 1e6 * std::chrono::duration<double>(t3 - t2).count() / n_test;
  out["config"] = SpgpConfigToJson(cfg);
  return out;
}

// the test file defines every output's nMSE: at least two rows and no constant output
void CheckTestTargets(const std::string& path, int n_in, const Table& test) {
  if (test.y.cols() < 2) {
    throw ConfigError(path, "",
                      "has " + std::to_string(test.y.cols()) +
                          " data row; the nMSE (the error over the outputs' variance) needs at "
                          "least 2");
  }
  for (Eigen::Index k = 0; k < test.y.rows(); ++k) {
    const double lo = test.y.row(k).minCoeff(), hi = test.y.row(k).maxCoeff();
    if (lo == hi) {
      throw ConfigError(path, "column " + std::to_string(n_in + k + 1),
                        "output " + std::to_string(k + 1) +
                            " is constant over the test rows: its nMSE (the error over its "
                            "variance) is undefined");
    }
  }
}

}  // namespace

int RunLearnCommand(std::span<const std::string> args) {
  bool help = false;
  const Options o = ParseOptions(args, &help);
  if (help) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  const Table train = ReadCsv(o.train, o.inputs, -1);
  const int n_out = static_cast<int>(train.y.rows());
  const Table test = ReadCsv(o.test, o.inputs, o.inputs + n_out);
  CheckTestTargets(o.test, o.inputs, test);
  const nlohmann::json out =
      o.learner == "spgp" ? RunSpgp(o, train, test) : RunLwpr(o, train, test);
  std::printf("%s\n", out.dump().c_str());
  return 0;
}

}  // namespace adb::learn
