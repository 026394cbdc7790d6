// Tests for common/check.cc.

#include "common/check.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace adb {
namespace {

TEST(CheckTest, ThrowUnlessThrowsWithConditionText) {
  EXPECT_NO_THROW(ADB_THROW_UNLESS(1 + 1 == 2));
  try {
    ADB_THROW_UNLESS(1 + 1 == 3);
    FAIL() << "expected a throw";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("1 + 1 == 3"), std::string::npos) << e.what();
  }
}

TEST(CheckTest, SizeMismatchNamesBothSizes) {
  try {
    ADB_CHECK_SIZE(3, 7);
    FAIL() << "expected a throw";
  } catch (const std::logic_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("is 3, expected 7"), std::string::npos) << what;
  }
}

TEST(CheckTest, DemandAborts) { EXPECT_DEATH(ADB_DEMAND(false), "condition 'false' failed"); }

}  // namespace
}  // namespace adb
