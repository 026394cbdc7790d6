#include "learn/spgp_config.h"

#include <cmath>

#include "common/config_error.h"
#include "common/json_fields.h"

namespace adb::learn {
namespace {

using nlohmann::json;

constexpr const char* kAllowedKeys =
    "pseudo_inputs, iterations, seed, init, jitter, init_length_scale, init_signal_variance, "
    "init_noise_variance, gradient_tolerance, learn_pseudo_inputs, kmeans_iterations";

// a seed: an integer in [0, 2^63)
std::uint64_t GetSeed(const json& v, const std::string& file, const std::string& key) {
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (u <= 9223372036854775807ULL) return u;
  } else if (v.is_number_integer() && v.get<long long>() >= 0) {
    return static_cast<std::uint64_t>(v.get<long long>());
  }
  throw ConfigError(file, key, "must be an integer in [0, 2^63), got " + v.dump());
}

}  // namespace

SpgpConfig ParseSpgpConfig(const json& j, const std::string& file, const std::string& path) {
  if (!j.is_object()) throw ConfigError(file, path, "must be a JSON object, got " + j.dump());
  SpgpConfig c;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& k = it.key();
    const json& v = it.value();
    const std::string key = JsonPathJoin(path, k);
    if (k == "pseudo_inputs") {
      c.pseudo_inputs = JsonInteger(v, 1, file, key);
    } else if (k == "iterations") {
      c.iterations = JsonInteger(v, 0, file, key);
    } else if (k == "seed") {
      c.seed = GetSeed(v, file, key);
    } else if (k == "init") {
      if (v == "random") {
        c.init = SpgpInit::kRandom;
      } else if (v == "kmeans") {
        c.init = SpgpInit::kKmeans;
      } else {
        throw ConfigError(file, key, "must be \"random\" or \"kmeans\", got " + v.dump());
      }
    } else if (k == "jitter") {
      c.jitter = JsonNonNegative(v, file, key);
    } else if (k == "init_length_scale") {
      if (v == "auto") {
        c.init_length_scale.reset();
      } else if (v.is_number()) {
        c.init_length_scale = JsonPositive(v, file, key);
      } else {
        throw ConfigError(file, key, "must be a number > 0 or \"auto\", got " + v.dump());
      }
    } else if (k == "init_signal_variance") {
      c.init_signal_variance = JsonPositive(v, file, key);
    } else if (k == "init_noise_variance") {
      c.init_noise_variance = JsonPositive(v, file, key);
    } else if (k == "gradient_tolerance") {
      c.gradient_tolerance = JsonNonNegative(v, file, key);
    } else if (k == "learn_pseudo_inputs") {
      c.learn_pseudo_inputs = JsonBool(v, file, key);
    } else if (k == "kmeans_iterations") {
      c.kmeans_iterations = JsonInteger(v, 0, file, key);
    } else {
      throw ConfigError(file, key, std::string("unknown key; allowed: ") + kAllowedKeys);
    }
  }
  ValidateSpgpConfig(c, file, path);
  return c;
}

void ValidateSpgpConfig(const SpgpConfig& c, const std::string& file, const std::string& path) {
  const auto key = [&](const char* k) { return JsonPathJoin(path, k); };
  if (c.pseudo_inputs < 1) {
    throw ConfigError(file, key("pseudo_inputs"),
                      "must be >= 1, got " + std::to_string(c.pseudo_inputs));
  }
  if (c.iterations < 0) {
    throw ConfigError(file, key("iterations"), "must be >= 0, got " + std::to_string(c.iterations));
  }
  if (!(c.jitter >= 0.0) || !std::isfinite(c.jitter)) {
    throw ConfigError(file, key("jitter"),
                      "must be finite and >= 0, got " + ExactNumberText(c.jitter));
  }
  if (c.init_length_scale &&
      (!(*c.init_length_scale > 0.0) || !std::isfinite(*c.init_length_scale))) {
    throw ConfigError(file, key("init_length_scale"),
                      "must be finite and > 0, got " + ExactNumberText(*c.init_length_scale));
  }
  if (!(c.init_signal_variance > 0.0) || !std::isfinite(c.init_signal_variance)) {
    throw ConfigError(file, key("init_signal_variance"),
                      "must be finite and > 0, got " + ExactNumberText(c.init_signal_variance));
  }
  if (!(c.init_noise_variance > 0.0) || !std::isfinite(c.init_noise_variance)) {
    throw ConfigError(file, key("init_noise_variance"),
                      "must be finite and > 0, got " + ExactNumberText(c.init_noise_variance));
  }
  if (!(c.gradient_tolerance >= 0.0) || !std::isfinite(c.gradient_tolerance)) {
    throw ConfigError(file, key("gradient_tolerance"),
                      "must be finite and >= 0, got " + ExactNumberText(c.gradient_tolerance));
  }
  if (c.kmeans_iterations < 0) {
    throw ConfigError(file, key("kmeans_iterations"),
                      "must be >= 0, got " + std::to_string(c.kmeans_iterations));
  }
}

json SpgpConfigToJson(const SpgpConfig& c) {
  json j;
  j["pseudo_inputs"] = c.pseudo_inputs;
  j["iterations"] = c.iterations;
  j["seed"] = c.seed;
  j["init"] = c.init == SpgpInit::kRandom ? "random" : "kmeans";
  j["jitter"] = c.jitter;
  if (c.init_length_scale) {
    j["init_length_scale"] = *c.init_length_scale;
  } else {
    j["init_length_scale"] = "auto";
  }
  j["init_signal_variance"] = c.init_signal_variance;
  j["init_noise_variance"] = c.init_noise_variance;
  j["gradient_tolerance"] = c.gradient_tolerance;
  j["learn_pseudo_inputs"] = c.learn_pseudo_inputs;
  j["kmeans_iterations"] = c.kmeans_iterations;
  return j;
}

}  // namespace adb::learn
