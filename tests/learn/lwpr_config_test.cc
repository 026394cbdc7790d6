// Tests for learn/lwpr_config.cc.

#include "learn/lwpr_config.h"

#include <gtest/gtest.h>

namespace adb::learn {
namespace {

TEST(LwprConfigTest, Placeholder) { EXPECT_EQ(DefaultLwprConfig(2, 1).n_in, 2); }

}  // namespace
}  // namespace adb::learn
