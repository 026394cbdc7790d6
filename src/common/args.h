#pragma once

/// @file
/// Reading a command line: options as `--name VALUE` or `--name=VALUE`, flags, positional
/// arguments. Every mistake is a ConfigError naming the option (the CLI exits with 2).
///
/// ```cpp
/// ArgReader a(args, "run");
/// while (a.Next()) {
///   if (a.Is("--out")) out = a.Value();
///   else if (a.Is("--jobs", "-j")) jobs = static_cast<int>(a.Integer(1, 1024));
///   else if (a.Is("--resume")) resume = true;
///   else if (a.IsOption()) a.Unknown();
///   else inputs.push_back(a.arg());
/// }
/// ```

#include <span>
#include <string>
#include <string_view>

namespace adb {

class ArgReader {
 public:
  /// @param command  the subcommand's name, for the "see 'adaptbench COMMAND --help'" hint
  ArgReader(std::span<const std::string> args, std::string command);

  /// Moves to the next argument; false when none is left.
  /// @throws ConfigError if the previous argument was a flag given a value (`--flag=x`).
  bool Next();

  /// The current argument; for `--name=value` only `--name`.
  const std::string& arg() const { return arg_; }
  /// True when the current argument is `name` (or `alias`).
  bool Is(std::string_view name, std::string_view alias = {}) const;
  /// True when the current argument looks like an option (`-x`, `--x`); a lone `-` does not.
  bool IsOption() const { return arg_.size() > 1 && arg_[0] == '-'; }

  /// The current option's value: the text after '=' or the next argument.
  /// @throws ConfigError "needs a value" when there is none.
  std::string Value();
  /// The value as a finite number. @throws ConfigError "must be a number, got '...'".
  double Number();
  /// The value as an integer in [lo, hi]. @throws ConfigError "expected an integer in [lo, hi]".
  long long Integer(long long lo, long long hi);

  /// @throws ConfigError "unknown option (see 'adaptbench COMMAND --help')" for the current
  /// argument.
  [[noreturn]] void Unknown() const;

 private:
  std::span<const std::string> args_;
  std::string command_;
  std::size_t next_ = 0;
  std::string arg_, inline_value_;
  bool has_inline_ = false, inline_used_ = false;
};

}  // namespace adb
