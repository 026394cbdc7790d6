#pragma once

/// @file
/// The assert/throw trio (style.md §5).
/// - `ADB_THROW_UNLESS(cond)`: always on; throws std::logic_error naming the condition and site.
/// - `ADB_DEMAND(cond)`: always on; prints the condition and site, then aborts.
/// - `ADB_ASSERT(cond)`: debug builds only; may be expensive.
/// - `ADB_CHECK_SIZE(actual, expected)`: throws with both sizes when they differ.

#include <string>

namespace adb::internal {

[[noreturn]] void ThrowFailedCheck(const char* condition, const char* file, int line,
                                   const std::string& message = {});
[[noreturn]] void AbortFailedCheck(const char* condition, const char* file, int line);
[[noreturn]] void ThrowSizeMismatch(const char* what, long actual, long expected, const char* file,
                                    int line);

}  // namespace adb::internal

#define ADB_THROW_UNLESS(cond)                                                 \
  do {                                                                         \
    if (!(cond)) ::adb::internal::ThrowFailedCheck(#cond, __FILE__, __LINE__); \
  } while (0)

#define ADB_THROW_UNLESS_MSG(cond, msg)                                             \
  do {                                                                              \
    if (!(cond)) ::adb::internal::ThrowFailedCheck(#cond, __FILE__, __LINE__, msg); \
  } while (0)

#define ADB_DEMAND(cond)                                                       \
  do {                                                                         \
    if (!(cond)) ::adb::internal::AbortFailedCheck(#cond, __FILE__, __LINE__); \
  } while (0)

#ifdef NDEBUG
#define ADB_ASSERT(cond) \
  do {                   \
  } while (0)
#else
#define ADB_ASSERT(cond) ADB_DEMAND(cond)
#endif

#define ADB_CHECK_SIZE(actual, expected)                                                           \
  do {                                                                                             \
    const long adb_actual_ = static_cast<long>(actual);                                            \
    const long adb_expected_ = static_cast<long>(expected);                                        \
    if (adb_actual_ != adb_expected_)                                                              \
      ::adb::internal::ThrowSizeMismatch(#actual, adb_actual_, adb_expected_, __FILE__, __LINE__); \
  } while (0)
