#pragma once

/// @file
/// The error for bad user input: sweep, robot, payload and learner configuration files.

#include <stdexcept>
#include <string>

namespace adb {

/// Bad configuration input. The message names the file (when known), the key path of the
/// offending field and what was wrong with it, e.g.
/// `assets/sweeps/x.json: runs[3].lwpr.w_gen: must be in (0, 1), got 1.5`.
/// `main()` prints it and exits with code 2.
class ConfigError : public std::runtime_error {
 public:
  /// @param file  the input file, or empty when the input did not come from a file
  /// @param path  the key path inside the document (JSON pointer-like, or an XML element)
  /// @param message  what is wrong, with the bad value and the allowed values
  ConfigError(std::string file, std::string path, const std::string& message);

  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }

 private:
  std::string file_;
  std::string path_;
};

}  // namespace adb
