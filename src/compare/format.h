#pragma once

/// @file
/// Number formatting shared by the compare and history outputs.

#include <cmath>
#include <cstdio>
#include <string>

namespace adb::compare {

/// `x` formatted by a printf format with one double conversion.
inline std::string Fmt(const char* format, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, x);
  return buf;
}

/// A relative change as a signed percentage: "+12.3%", "-inf", "n/a".
inline std::string Percent(double rel) {
  if (std::isnan(rel)) return "n/a";
  if (std::isinf(rel)) return rel > 0 ? "+inf" : "-inf";
  return Fmt("%+.1f%%", 100.0 * rel);
}

}  // namespace adb::compare
