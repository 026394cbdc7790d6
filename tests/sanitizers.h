#pragma once

/// @file
/// What the sanitizer build (the `dev` preset) runs. AddressSanitizer and UBSan find a bad
/// access or undefined behaviour the first time a code path runs; a test that repeats one path
/// hundreds of times to estimate a rate (a false-alarm rate, a separation rate over eight seeds,
/// a million HMM steps) adds minutes under them and nothing they can find. Such a test states
/// its property in the release build and is skipped in the sanitizer build, where a shorter test
/// runs the same code.

#include <gtest/gtest.h>

namespace adb::test {

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
inline constexpr bool kUnderSanitizers = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
inline constexpr bool kUnderSanitizers = true;
#else
inline constexpr bool kUnderSanitizers = false;
#endif
#else
inline constexpr bool kUnderSanitizers = false;
#endif

}  // namespace adb::test

/// Skips a repetition test under the sanitizers; `covered_by` names the shorter test that runs
/// the same code there.
#define ADB_REPETITION_TEST(covered_by)                                               \
  do {                                                                                \
    if (::adb::test::kUnderSanitizers) {                                              \
      GTEST_SKIP() << "a repetition test (release build only); under the sanitizers " \
                   << (covered_by) << " runs the same code";                          \
    }                                                                                 \
  } while (false)
