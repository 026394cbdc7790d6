#pragma once

/// @file
/// The subcommands of the adaptbench CLI. Each takes the arguments after its name and returns
/// the process exit code: 0 success, 1 a run failed, 2 bad input (printed on stderr).

#include <span>
#include <string>

namespace adb::app {

using Args = std::span<const std::string>;

/// `adaptbench demo`: a short simulation of both arms that prints its figures.
int RunDemo(Args args);

}  // namespace adb::app
