#pragma once

/// @file
/// What this binary was built from and how: fixed when the build is configured. The values live
/// in one translation unit (build_info.cc), so that every other file compiles identically in
/// every checkout and a compiler cache shares those compilations between clones.

#include <string_view>

namespace adb::build {

/// The source tree the binary was configured from (its assets, reports and tests).
std::string_view SourceDir();
/// "Release", "Debug", ...
std::string_view BuildType();
/// "GNU 12.2.0".
std::string_view Compiler();
/// The compiler flags every project file is built with.
std::string_view CxxFlags();
/// The project version (`project(... VERSION)`).
std::string_view Version();
/// The commit checked out when the build was configured, or "unknown".
std::string_view ConfiguredCommit();

}  // namespace adb::build
