#pragma once

/// @file
/// Strict reading of fields of a JSON configuration document. Every function names `file` and
/// the key path `path` in the ConfigError it throws, with the bad value.

#include <nlohmann/json.hpp>
#include <set>
#include <string>

namespace adb {

/// A finite number.
double JsonNumber(const nlohmann::json& j, const std::string& file, const std::string& path);
/// A finite number > 0.
double JsonPositive(const nlohmann::json& j, const std::string& file, const std::string& path);
/// A finite number >= 0.
double JsonNonNegative(const nlohmann::json& j, const std::string& file, const std::string& path);
/// An integer >= lo (and <= 1e9).
int JsonInteger(const nlohmann::json& j, int lo, const std::string& file, const std::string& path);
/// true or false.
bool JsonBool(const nlohmann::json& j, const std::string& file, const std::string& path);
/// The key path of `key` inside `path` ("path.key", or "key" when path is empty).
std::string JsonPathJoin(const std::string& path, const std::string& key);
/// A number as messages show it: all 17 significant digits when it needs them.
std::string ExactNumberText(double v);
/// Throws for the first key of the object `j` that is not in `allowed`, listing the allowed ones.
void JsonCheckKeys(const nlohmann::json& j, const std::set<std::string>& allowed,
                   const std::string& file, const std::string& path);

/// Checks a file path that a configuration file gives for an entry (a robot's URDF, a payload
/// or load schedule file): it must end in `extension` (".urdf", ".json"), be relative and hold
/// no ".." and no control character, so that a configuration reaches no file outside the
/// directory it is run from (an asset is given by its name instead).
void JsonCheckEntryPath(const std::string& entry, const std::string& extension,
                        const std::string& file, const std::string& path);

}  // namespace adb
