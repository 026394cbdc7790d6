#include "common/json_fields.h"

#include <cmath>
#include <sstream>

#include "common/config_error.h"

namespace adb {

double JsonNumber(const nlohmann::json& j, const std::string& file, const std::string& path) {
  if (!j.is_number()) throw ConfigError(file, path, "must be a number, got " + j.dump());
  const double v = j.get<double>();
  if (!std::isfinite(v)) throw ConfigError(file, path, "must be finite");
  return v;
}

double JsonPositive(const nlohmann::json& j, const std::string& file, const std::string& path) {
  const double v = JsonNumber(j, file, path);
  if (!(v > 0.0)) throw ConfigError(file, path, "must be > 0, got " + j.dump());
  return v;
}

double JsonNonNegative(const nlohmann::json& j, const std::string& file, const std::string& path) {
  const double v = JsonNumber(j, file, path);
  if (v < 0.0) throw ConfigError(file, path, "must be >= 0, got " + j.dump());
  return v;
}

int JsonInteger(const nlohmann::json& j, int lo, const std::string& file, const std::string& path) {
  if (!j.is_number_integer() && !j.is_number_unsigned()) {
    throw ConfigError(file, path, "must be an integer, got " + j.dump());
  }
  const long long v = j.get<long long>();
  if (v < lo || v > 1000000000LL) {
    throw ConfigError(file, path, "must be >= " + std::to_string(lo) + ", got " + j.dump());
  }
  return static_cast<int>(v);
}

bool JsonBool(const nlohmann::json& j, const std::string& file, const std::string& path) {
  if (!j.is_boolean()) throw ConfigError(file, path, "must be true or false, got " + j.dump());
  return j.get<bool>();
}

std::string JsonPathJoin(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string ExactNumberText(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

void JsonCheckKeys(const nlohmann::json& j, const std::set<std::string>& allowed,
                   const std::string& file, const std::string& path) {
  for (const auto& [key, v] : j.items()) {
    if (allowed.count(key) == 0) {
      std::string names;
      for (const auto& a : allowed) names += (names.empty() ? "" : ", ") + a;
      throw ConfigError(file, path + "." + key, "unknown key (allowed: " + names + ")");
    }
  }
}

}  // namespace adb
