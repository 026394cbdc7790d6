#include "learn/lwpr_config.h"

#include <Eigen/Cholesky>
#include <cmath>

#include "common/check.h"
#include "common/config_error.h"
#include "common/json_fields.h"

namespace adb::learn {
namespace {

using nlohmann::json;

// reads a finite number or throws naming the key
double GetNumber(const json& v, const std::string& file, const std::string& key) {
  if (!v.is_number()) throw ConfigError(file, key, "must be a number, got " + v.dump());
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw ConfigError(file, key, "must be finite, got " + v.dump());
  return d;
}

int GetInt(const json& v, const std::string& file, const std::string& key) {
  if (!v.is_number_integer()) throw ConfigError(file, key, "must be an integer, got " + v.dump());
  const long long i = v.get<long long>();
  if (i < -1000000000LL || i > 1000000000LL) {
    throw ConfigError(file, key, "is out of range, got " + v.dump());
  }
  return static_cast<int>(i);
}

// a scalar (times I, or in every entry), a vector (the diagonal) or an n x n matrix (rows)
Eigen::MatrixXd GetSquare(const json& v, int n, bool scalar_fills, const std::string& file,
                          const std::string& key) {
  if (v.is_number()) {
    const double s = GetNumber(v, file, key);
    if (scalar_fills) return Eigen::MatrixXd::Constant(n, n, s);
    return s * Eigen::MatrixXd::Identity(n, n);
  }
  if (!v.is_array()) {
    throw ConfigError(file, key, "must be a number, a vector or a matrix, got " + v.dump());
  }
  if (static_cast<int>(v.size()) != n) {
    throw ConfigError(
        file, key,
        "must have " + std::to_string(n) + " entries (n_in), got " + std::to_string(v.size()));
  }
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n, n);
  const bool is_matrix = n > 0 && v[0].is_array();
  for (int i = 0; i < n; ++i) {
    const std::string ki = key + "[" + std::to_string(i) + "]";
    if (!is_matrix) {
      m(i, i) = GetNumber(v[i], file, ki);
      continue;
    }
    if (!v[i].is_array() || static_cast<int>(v[i].size()) != n) {
      throw ConfigError(file, ki, "must be a row of " + std::to_string(n) + " numbers");
    }
    for (int k = 0; k < n; ++k)
      m(i, k) = GetNumber(v[i][k], file, ki + "[" + std::to_string(k) + "]");
  }
  return m;
}

Eigen::VectorXd GetVector(const json& v, int n, const std::string& file, const std::string& key) {
  if (v.is_number()) return Eigen::VectorXd::Constant(n, GetNumber(v, file, key));
  if (!v.is_array() || static_cast<int>(v.size()) != n) {
    throw ConfigError(
        file, key,
        "must be a number or a vector of " + std::to_string(n) + " numbers, got " + v.dump());
  }
  Eigen::VectorXd out(n);
  for (int i = 0; i < n; ++i) out(i) = GetNumber(v[i], file, key + "[" + std::to_string(i) + "]");
  return out;
}

json MatrixToJson(const Eigen::MatrixXd& m) {
  json rows = json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    json row = json::array();
    for (Eigen::Index k = 0; k < m.cols(); ++k) row.push_back(m(i, k));
    rows.push_back(std::move(row));
  }
  return rows;
}

json VectorToJson(const Eigen::VectorXd& v) {
  json out = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back(v(i));
  return out;
}

void RequireOpen01(double v, const std::string& file, const std::string& key) {
  if (!(v > 0.0 && v < 1.0))
    throw ConfigError(file, key, "must be in (0, 1), got " + ExactNumberText(v));
}

}  // namespace

LwprConfig DefaultLwprConfig(int n_in, int n_out) {
  ADB_THROW_UNLESS_MSG(n_in >= 1 && n_out >= 1, "LWPR needs n_in >= 1 and n_out >= 1");
  LwprConfig c;
  c.n_in = n_in;
  c.n_out = n_out;
  c.init_D = 25.0 * Eigen::MatrixXd::Identity(n_in, n_in);
  c.init_alpha = Eigen::MatrixXd::Constant(n_in, n_in, 50.0);
  c.norm_in = Eigen::VectorXd::Ones(n_in);
  c.norm_out = Eigen::VectorXd::Ones(n_out);
  return c;
}

LwprConfig ParseLwprConfig(const json& j, int n_in, int n_out, const std::string& file,
                           const std::string& path) {
  if (n_in < 1 || n_out < 1) {
    throw ConfigError(file, path, "LWPR needs at least one input and one output");
  }
  if (!j.is_object()) throw ConfigError(file, path, "must be a JSON object, got " + j.dump());
  LwprConfig c = DefaultLwprConfig(n_in, n_out);
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& k = it.key();
    const json& v = it.value();
    const std::string key = JsonPathJoin(path, k);
    if (k == "n_in" || k == "n_out") {
      const int given = GetInt(v, file, key);
      const int expected = k == "n_in" ? n_in : n_out;
      if (given != expected) {
        throw ConfigError(file, key,
                          "does not match the data: expected " + std::to_string(expected) +
                              ", got " + std::to_string(given));
      }
    } else if (k == "init_D") {
      c.init_D = GetSquare(v, n_in, false, file, key);
    } else if (k == "init_alpha") {
      c.init_alpha = GetSquare(v, n_in, true, file, key);
    } else if (k == "diag_only") {
      c.diag_only = JsonBool(v, file, key);
    } else if (k == "update_D") {
      c.update_D = JsonBool(v, file, key);
    } else if (k == "meta") {
      c.meta = JsonBool(v, file, key);
    } else if (k == "meta_rate") {
      c.meta_rate = GetNumber(v, file, key);
    } else if (k == "penalty") {
      c.penalty = GetNumber(v, file, key);
    } else if (k == "w_gen") {
      c.w_gen = GetNumber(v, file, key);
    } else if (k == "w_prune") {
      c.w_prune = GetNumber(v, file, key);
    } else if (k == "kernel") {
      if (v == "Gaussian") {
        c.kernel = LwprKernel::kGaussian;
      } else if (v == "BiSquare") {
        c.kernel = LwprKernel::kBiSquare;
      } else {
        throw ConfigError(file, key, "must be \"Gaussian\" or \"BiSquare\", got " + v.dump());
      }
    } else if (k == "init_lambda") {
      c.init_lambda = GetNumber(v, file, key);
    } else if (k == "final_lambda") {
      c.final_lambda = GetNumber(v, file, key);
    } else if (k == "tau_lambda") {
      c.tau_lambda = GetNumber(v, file, key);
    } else if (k == "add_threshold") {
      c.add_threshold = GetNumber(v, file, key);
    } else if (k == "n_reg") {
      c.n_reg = GetInt(v, file, key);
    } else if (k == "max_reg") {
      c.max_reg = GetInt(v, file, key);
    } else if (k == "init_S2") {
      c.init_S2 = GetNumber(v, file, key);
    } else if (k == "norm_in") {
      c.norm_in = GetVector(v, n_in, file, key);
    } else if (k == "norm_out") {
      c.norm_out = GetVector(v, n_out, file, key);
    } else if (k == "w_cutoff") {
      c.w_cutoff = GetNumber(v, file, key);
    } else if (k == "max_fields") {
      c.max_fields = GetInt(v, file, key);
    } else if (k == "scan_bound") {
      c.scan_bound = JsonBool(v, file, key);
    } else if (k == "nonfinite") {
      if (v == "throw") {
        c.nonfinite = LwprNonFinite::kThrow;
      } else if (v == "skip") {
        c.nonfinite = LwprNonFinite::kSkip;
      } else {
        throw ConfigError(file, key, "must be \"throw\" or \"skip\", got " + v.dump());
      }
    } else {
      throw ConfigError(
          file, key,
          "unknown key; allowed: n_in, n_out, init_D, init_alpha, diag_only, update_D, meta, "
          "meta_rate, penalty, w_gen, w_prune, kernel, init_lambda, final_lambda, tau_lambda, "
          "add_threshold, n_reg, max_reg, init_S2, norm_in, norm_out, w_cutoff, max_fields, "
          "scan_bound, nonfinite");
    }
  }
  ValidateLwprConfig(c, file, path);
  return c;
}

void ValidateLwprConfig(const LwprConfig& c, const std::string& file, const std::string& path) {
  const auto key = [&](const char* k) { return JsonPathJoin(path, k); };
  if (c.n_in < 1)
    throw ConfigError(file, key("n_in"), "must be >= 1, got " + std::to_string(c.n_in));
  if (c.n_out < 1) {
    throw ConfigError(file, key("n_out"), "must be >= 1, got " + std::to_string(c.n_out));
  }
  const auto dims = [&](const Eigen::MatrixXd& m, long r, long cols, const char* k) {
    if (m.rows() != r || m.cols() != cols) {
      throw ConfigError(file, key(k),
                        "must be " + std::to_string(r) + " x " + std::to_string(cols) + ", got " +
                            std::to_string(m.rows()) + " x " + std::to_string(m.cols()));
    }
    if (!m.allFinite()) throw ConfigError(file, key(k), "must be finite");
  };
  dims(c.init_D, c.n_in, c.n_in, "init_D");
  dims(c.init_alpha, c.n_in, c.n_in, "init_alpha");
  dims(c.norm_in, c.n_in, 1, "norm_in");
  dims(c.norm_out, c.n_out, 1, "norm_out");
  // init_D symmetric positive definite (and diagonal when diag_only)
  if (!(c.init_D - c.init_D.transpose()).isZero(1e-12 * (1.0 + c.init_D.cwiseAbs().maxCoeff()))) {
    throw ConfigError(file, key("init_D"), "must be symmetric");
  }
  Eigen::LLT<Eigen::MatrixXd> llt(c.init_D);
  if (llt.info() != Eigen::Success || (c.init_D.diagonal().array() <= 0.0).any()) {
    throw ConfigError(file, key("init_D"), "must be positive definite");
  }
  if (c.diag_only) {
    Eigen::MatrixXd off = c.init_D;
    off.diagonal().setZero();
    if (!off.isZero(0.0)) {
      throw ConfigError(file, key("init_D"), "must be diagonal when diag_only is true");
    }
  }
  if ((c.init_alpha.array() <= 0.0).any()) {
    throw ConfigError(file, key("init_alpha"), "every entry must be > 0");
  }
  if ((c.norm_in.array() <= 0.0).any())
    throw ConfigError(file, key("norm_in"), "every entry must be > 0");
  if ((c.norm_out.array() <= 0.0).any()) {
    throw ConfigError(file, key("norm_out"), "every entry must be > 0");
  }
  RequireOpen01(c.w_gen, file, key("w_gen"));
  if (!(c.w_prune > c.w_gen && c.w_prune <= 1.0)) {
    throw ConfigError(file, key("w_prune"),
                      "must be in (w_gen, 1] = (" + ExactNumberText(c.w_gen) + ", 1], got " +
                          ExactNumberText(c.w_prune));
  }
  if (!(c.w_cutoff > 0.0 && c.w_cutoff <= 0.1 * c.w_gen)) {
    throw ConfigError(file, key("w_cutoff"),
                      "must be in (0, 0.1 w_gen] = (0, " + ExactNumberText(0.1 * c.w_gen) +
                          "], got " + ExactNumberText(c.w_cutoff));
  }
  if (!(c.meta_rate >= 0.0)) {
    throw ConfigError(file, key("meta_rate"), "must be >= 0, got " + ExactNumberText(c.meta_rate));
  }
  if (!(c.penalty >= 0.0))
    throw ConfigError(file, key("penalty"), "must be >= 0, got " + ExactNumberText(c.penalty));
  const auto lambda = [&](double v, const char* k) {
    if (!(v > 0.0 && v <= 1.0))
      throw ConfigError(file, key(k), "must be in (0, 1], got " + ExactNumberText(v));
  };
  lambda(c.init_lambda, "init_lambda");
  lambda(c.final_lambda, "final_lambda");
  if (!(c.tau_lambda >= 0.0 && c.tau_lambda <= 1.0)) {
    throw ConfigError(file, key("tau_lambda"),
                      "must be in [0, 1], got " + ExactNumberText(c.tau_lambda));
  }
  if (!(c.add_threshold > 0.0 && c.add_threshold <= 1.0)) {
    throw ConfigError(file, key("add_threshold"),
                      "must be in (0, 1], got " + ExactNumberText(c.add_threshold));
  }
  if (!(c.init_S2 > 0.0))
    throw ConfigError(file, key("init_S2"), "must be > 0, got " + ExactNumberText(c.init_S2));
  if (c.max_reg < 0 || c.max_reg > c.n_in) {
    throw ConfigError(file, key("max_reg"),
                      "must be in [0, n_in] = [0, " + std::to_string(c.n_in) + "], got " +
                          std::to_string(c.max_reg));
  }
  if (c.n_reg < 1)
    throw ConfigError(file, key("n_reg"), "must be >= 1, got " + std::to_string(c.n_reg));
  if (c.max_fields < 1) {
    throw ConfigError(file, key("max_fields"), "must be >= 1, got " + std::to_string(c.max_fields));
  }
}

json LwprConfigToJson(const LwprConfig& c) {
  json j;
  j["n_in"] = c.n_in;
  j["n_out"] = c.n_out;
  j["init_D"] = MatrixToJson(c.init_D);
  j["init_alpha"] = MatrixToJson(c.init_alpha);
  j["diag_only"] = c.diag_only;
  j["update_D"] = c.update_D;
  j["meta"] = c.meta;
  j["meta_rate"] = c.meta_rate;
  j["penalty"] = c.penalty;
  j["w_gen"] = c.w_gen;
  j["w_prune"] = c.w_prune;
  j["kernel"] = c.kernel == LwprKernel::kGaussian ? "Gaussian" : "BiSquare";
  j["init_lambda"] = c.init_lambda;
  j["final_lambda"] = c.final_lambda;
  j["tau_lambda"] = c.tau_lambda;
  j["add_threshold"] = c.add_threshold;
  j["n_reg"] = c.n_reg;
  j["max_reg"] = c.max_reg;
  j["init_S2"] = c.init_S2;
  j["norm_in"] = VectorToJson(c.norm_in);
  j["norm_out"] = VectorToJson(c.norm_out);
  j["w_cutoff"] = c.w_cutoff;
  j["max_fields"] = c.max_fields;
  j["scan_bound"] = c.scan_bound;
  j["nonfinite"] = c.nonfinite == LwprNonFinite::kThrow ? "throw" : "skip";
  return j;
}

}  // namespace adb::learn
