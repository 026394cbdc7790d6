#include "common/args.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <system_error>

#include "common/config_error.h"

namespace adb {

ArgReader::ArgReader(std::span<const std::string> args, std::string command)
    : args_(args), command_(std::move(command)) {}

bool ArgReader::Next() {
  if (has_inline_ && !inline_used_)
    throw ConfigError("", arg_, "takes no value, got '" + inline_value_ + "'");
  if (next_ >= args_.size()) return false;
  arg_ = args_[next_++];
  has_inline_ = inline_used_ = false;
  inline_value_.clear();
  if (const std::size_t eq = arg_.find('='); arg_.rfind("--", 0) == 0 && eq != std::string::npos) {
    inline_value_ = arg_.substr(eq + 1);
    arg_.resize(eq);
    has_inline_ = true;
  } else if (arg_.size() > 2 && arg_[0] == '-' && arg_[1] != '-' &&
             std::isalpha(static_cast<unsigned char>(arg_[1]))) {
    // a short option with its value attached: -j2
    inline_value_ = arg_.substr(2);
    arg_.resize(2);
    has_inline_ = true;
  }
  return true;
}

bool ArgReader::Is(std::string_view name, std::string_view alias) const {
  return arg_ == name || (!alias.empty() && arg_ == alias);
}

std::string ArgReader::Value() {
  if (has_inline_) {
    inline_used_ = true;
    return inline_value_;
  }
  if (next_ >= args_.size()) throw ConfigError("", arg_, "needs a value");
  return args_[next_++];
}

double ArgReader::Number() {
  const std::string text = Value();
  double x = 0.0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), x);
  if (text.empty() || ec != std::errc() || ptr != text.data() + text.size() || !std::isfinite(x)) {
    throw ConfigError("", arg_, "must be a number, got '" + text + "'");
  }
  return x;
}

long long ArgReader::Integer(long long lo, long long hi) {
  const std::string text = Value();
  long long v = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc() || ptr != text.data() + text.size() || v < lo || v > hi) {
    throw ConfigError("", arg_,
                      "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                          "], got '" + text + "'");
  }
  return v;
}

void ArgReader::Unknown() const {
  if (!IsOption()) {
    throw ConfigError(
        "", arg_,
        "unexpected argument: options are named (see 'adaptbench " + command_ + " --help')");
  }
  throw ConfigError("", arg_, "unknown option (see 'adaptbench " + command_ + " --help')");
}

}  // namespace adb
