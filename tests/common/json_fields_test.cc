// Tests for common/json_fields.cc.

#include "common/json_fields.h"

#include <gtest/gtest.h>

#include "common/config_error.h"

namespace adb {
namespace {

using nlohmann::json;

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(JsonFieldsTest, NumbersAreCheckedWithFileAndPath) {
  EXPECT_DOUBLE_EQ(JsonPositive(json(2.5), "f.json", "a.b"), 2.5);
  EXPECT_EQ(ErrorOf([] { JsonPositive(json(0), "f.json", "a.b"); }),
            "f.json: a.b: must be > 0, got 0");
  EXPECT_EQ(ErrorOf([] { JsonNonNegative(json(-1), "f.json", "x"); }),
            "f.json: x: must be >= 0, got -1");
  EXPECT_EQ(ErrorOf([] { JsonNumber(json("3"), "f.json", "x"); }),
            "f.json: x: must be a number, got \"3\"");
  EXPECT_EQ(ErrorOf([] { JsonInteger(json(1.5), 0, "f.json", "n"); }),
            "f.json: n: must be an integer, got 1.5");
  EXPECT_EQ(ErrorOf([] { JsonInteger(json(-2), 0, "f.json", "n"); }),
            "f.json: n: must be >= 0, got -2");
}

TEST(JsonFieldsTest, UnknownKeysAreNamed) {
  EXPECT_EQ(ErrorOf([] {
              JsonCheckKeys(json{{"a", 1}, {"zz", 2}}, {"a", "b"}, "f.json", "root");
            }),
            "f.json: root.zz: unknown key (allowed: a, b)");
  EXPECT_EQ(ErrorOf([] {
              JsonCheckKeys(json{{"a", 1}}, {"a", "b"}, "f.json", "root");
            }),
            "no error");
}

}  // namespace
}  // namespace adb
