#include "common/json_fields.h"

#include <cmath>
#include <filesystem>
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
  // an unsigned beyond long long reads as negative: compare it unsigned
  if (j.is_number_unsigned() && j.get<unsigned long long>() > 1000000000ULL) {
    throw ConfigError(file, path, "must be at most 1000000000, got " + j.dump());
  }
  const long long v = j.get<long long>();
  if (v > 1000000000LL) {
    throw ConfigError(file, path, "must be at most 1000000000, got " + j.dump());
  }
  if (v < lo) {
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

void JsonCheckEntryPath(const std::string& entry, const std::string& extension,
                        const std::string& file, const std::string& path) {
  const std::string hint =
      " (give the name of an asset, or a relative path ending in " + extension + " without '..')";
  for (const char c : entry) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      throw ConfigError(file, path, "a file name must hold no control character" + hint);
    }
  }
  const std::filesystem::path p(entry);
  if (entry.empty() || p.is_absolute() || entry.front() == '/' || entry.front() == '~') {
    throw ConfigError(file, path, "'" + entry + "': an absolute path is not allowed" + hint);
  }
  for (const auto& part : p) {
    if (part == "..") {
      throw ConfigError(file, path, "'" + entry + "': '..' is not allowed" + hint);
    }
  }
  if (entry.size() <= extension.size() ||
      entry.compare(entry.size() - extension.size(), extension.size(), extension) != 0) {
    throw ConfigError(file, path, "'" + entry + "': a path must end in " + extension + hint);
  }
}

}  // namespace adb
