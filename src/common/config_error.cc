#include "common/config_error.h"

namespace adb {
namespace {

std::string Compose(const std::string& file, const std::string& path, const std::string& message) {
  std::string out;
  if (!file.empty()) out += file + ": ";
  if (!path.empty()) out += path + ": ";
  return out + message;
}

}  // namespace

ConfigError::ConfigError(std::string file, std::string path, const std::string& message)
    : std::runtime_error(Compose(file, path, message)),
      file_(std::move(file)),
      path_(std::move(path)) {}

}  // namespace adb
