// Tests for common/args.h: option values inline or separate, flags, positionals, errors.

#include "common/args.h"

#include <gtest/gtest.h>

#include <vector>

#include "common/config_error.h"

namespace adb {
namespace {

std::string ErrorOf(const std::vector<std::string>& args, const char* what) {
  ArgReader a(args, "cmd");
  try {
    while (a.Next()) {
      if (a.Is("--out", "-o")) {
        a.Value();
      } else if (a.Is("--alpha")) {
        a.Number();
      } else if (a.Is("--jobs")) {
        a.Integer(1, 64);
      } else if (a.Is("--flag")) {
      } else if (a.IsOption()) {
        a.Unknown();
      }
    }
  } catch (const ConfigError& e) {
    return e.what();
  }
  return std::string("(no error: ") + what + ")";
}

TEST(ArgReaderTest, ReadsOptionsFlagsAndPositionals) {
  const std::vector<std::string> args = {"in1", "--out",  "x.json", "--alpha=0.25", "-j",
                                         "3",   "--flag", "-",      "in2"};
  ArgReader a(args, "cmd");
  std::vector<std::string> positional;
  std::string out;
  double alpha = 0;
  long long jobs = 0;
  bool flag = false;
  while (a.Next()) {
    if (a.Is("--out")) {
      out = a.Value();
    } else if (a.Is("--alpha")) {
      alpha = a.Number();
    } else if (a.Is("--jobs", "-j")) {
      jobs = a.Integer(1, 64);
    } else if (a.Is("--flag")) {
      flag = true;
    } else if (a.IsOption()) {
      a.Unknown();
    } else {
      positional.push_back(a.arg());
    }
  }
  EXPECT_EQ(out, "x.json");
  EXPECT_EQ(alpha, 0.25);
  EXPECT_EQ(jobs, 3);
  EXPECT_TRUE(flag);
  EXPECT_EQ(positional, (std::vector<std::string>{"in1", "-", "in2"}));
}

TEST(ArgReaderTest, InlineValuesMayContainEqualsAndBeEmpty) {
  const std::vector<std::string> args = {"--out=a=b", "--out="};
  ArgReader a(args, "cmd");
  ASSERT_TRUE(a.Next());
  EXPECT_EQ(a.arg(), "--out");
  EXPECT_EQ(a.Value(), "a=b");
  ASSERT_TRUE(a.Next());
  EXPECT_EQ(a.Value(), "");
  EXPECT_FALSE(a.Next());
}

TEST(ArgReaderTest, ShortOptionsTakeAnAttachedValue) {
  const std::vector<std::string> args = {"-j2", "-ox.json", "-j", "4"};
  ArgReader a(args, "cmd");
  std::vector<std::string> seen;
  while (a.Next()) {
    ASSERT_TRUE(a.Is("-j") || a.Is("-o")) << a.arg();
    seen.push_back(a.arg() + "=" + a.Value());
  }
  EXPECT_EQ(seen, (std::vector<std::string>{"-j=2", "-o=x.json", "-j=4"}));
}

TEST(ArgReaderTest, MistakesNameTheOption) {
  EXPECT_EQ(ErrorOf({"--out"}, "missing value"), "--out: needs a value");
  EXPECT_EQ(ErrorOf({"--alpha", "x"}, "not a number"), "--alpha: must be a number, got 'x'");
  EXPECT_EQ(ErrorOf({"--alpha=1e999"}, "overflow"), "--alpha: must be a number, got '1e999'");
  EXPECT_EQ(ErrorOf({"--alpha", "0.5x"}, "trailing text"), "--alpha: must be a number, got '0.5x'");
  EXPECT_EQ(ErrorOf({"--jobs", "0"}, "out of range"),
            "--jobs: expected an integer in [1, 64], got '0'");
  EXPECT_EQ(ErrorOf({"--jobs", "2.5"}, "not an integer"),
            "--jobs: expected an integer in [1, 64], got '2.5'");
  EXPECT_EQ(ErrorOf({"--flag=yes"}, "flag with a value"), "--flag: takes no value, got 'yes'");
  EXPECT_EQ(ErrorOf({"--bogus", "1"}, "unknown"),
            "--bogus: unknown option (see 'adaptbench cmd --help')");
  EXPECT_EQ(ErrorOf({"--out", "a", "--flag"}, "fine"), "(no error: fine)");
  // a positional argument where a command takes none
  const std::vector<std::string> positional = {"sweep.json"};
  ArgReader a(positional, "cmd");
  ASSERT_TRUE(a.Next());
  try {
    a.Unknown();
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(
        e.what(),
        "sweep.json: unexpected argument: options are named (see 'adaptbench cmd --help')");
  }
}

}  // namespace
}  // namespace adb
