// Tests for common/json_io.cc.

#include "common/json_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "common/config_error.h"

namespace adb {
namespace {

namespace fs = std::filesystem;

class JsonIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("adb_json_io_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(JsonIoTest, MissingFileNamesTheFile) {
  const fs::path p = dir_ / "nope.json";
  try {
    ReadJsonFile(p);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), p.string());
    EXPECT_NE(std::string(e.what()).find("no such file"), std::string::npos);
  }
}

TEST_F(JsonIoTest, MalformedJsonGivesLineAndColumn) {
  const fs::path p = dir_ / "bad.json";
  std::ofstream(p) << "{\n  \"a\": 1,\n  \"b\": ]\n}\n";
  try {
    ReadJsonFile(p);
    FAIL();
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad.json"), std::string::npos) << what;
    EXPECT_NE(what.find("line 3"), std::string::npos) << what;
  }
}

TEST_F(JsonIoTest, NumberOverflowNamesTheFieldAndThePlace) {
  const fs::path p = dir_ / "overflow.json";
  std::ofstream(p) << "{\"loads\": [1, {\"name\": \"x\", \"time\": [0, 2]},\n"
                      "  {\"type\": \"sudden\", \"time\": 1e400}], \"seeds\": [1]}\n";
  try {
    ReadJsonFile(p);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), p.string());
    EXPECT_EQ(e.path(), "loads[2].time");
    const std::string what = e.what();
    EXPECT_NE(what.find("1e400 at line 2, column 30"), std::string::npos) << what;
  }
  // at the top level and in an array of arrays
  std::ofstream(p) << "[[1, 2], [3, -1E+999]]";
  try {
    ReadJsonFile(p);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.path(), "[1][1]");
    EXPECT_NE(std::string(e.what()).find("-1E+999 at line 1, column 14"), std::string::npos)
        << e.what();
  }
}

TEST_F(JsonIoTest, AtomicWriteReplacesAndLeavesNoTemporary) {
  const fs::path p = dir_ / "out.json";
  WriteFileAtomic(p, "{\"v\": 1}");
  WriteFileAtomic(p, "{\"v\": 2}");
  EXPECT_EQ(ReadJsonFile(p).at("v"), 2);
  int files = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir_)) ++files;
  EXPECT_EQ(files, 1);
}

TEST_F(JsonIoTest, AWriterInPiecesCommitsAllOrNothing) {
  const fs::path p = dir_ / "big.json";
  WriteFileAtomic(p, "old");
  std::string expected;
  {
    // pieces below and above the writer's buffer, then no commit: the old file stays
    AtomicFileWriter w(p);
    w.Append("abc");
    w.Append(std::string(3 << 20, 'x'));
  }
  EXPECT_EQ(ReadTextFile(p), "old");
  AtomicFileWriter w(p);
  for (int i = 0; i < 200000; ++i) {
    const std::string piece = std::to_string(i) + ",";
    w.Append(piece);
    expected += piece;
  }
  w.Append(std::string(2 << 20, 'y'));
  expected += std::string(2 << 20, 'y');
  w.Commit();
  EXPECT_EQ(ReadTextFile(p), expected);
  int files = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir_)) ++files;
  EXPECT_EQ(files, 1);  // no temporary left
}

TEST_F(JsonIoTest, AtomicWriteIntoMissingDirectoryThrows) {
  EXPECT_THROW(WriteFileAtomic(dir_ / "no" / "such" / "dir.json", "{}"), std::exception);
}

TEST_F(JsonIoTest, DuplicateKeyNamesThePathAndBothLines) {
  const fs::path p = dir_ / "dup.json";
  std::ofstream(p) << "{\"runs\": [{\"seeds\": [1]},\n  {\"seeds\": [1],\n"
                      "   \"seeds\": [7]}]}\n";
  try {
    ReadJsonFile(p);
    FAIL();
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.file(), p.string());
    EXPECT_EQ(e.path(), "runs[1].seeds") << what;
    EXPECT_NE(what.find("duplicate key"), std::string::npos) << what;
    EXPECT_NE(what.find("line 2 and line 3"), std::string::npos) << what;
  }
}

TEST_F(JsonIoTest, DuplicateKeyIsFoundThroughEscapesAndNotInStrings) {
  const fs::path escaped = dir_ / "escaped.json";
  std::ofstream(escaped) << "{\"a\": 1, \"\\u0061\": 2}";
  EXPECT_THROW(ReadJsonFile(escaped), ConfigError);
  // the same text as values, in arrays and nested objects, is no duplicate
  const fs::path fine = dir_ / "fine.json";
  std::ofstream(fine) << "{\"a\": \"a\", \"b\": [\"a\", {\"a\": \"x,\\\"a\\\":\"}], "
                         "\"c\": {\"a\": 1}, \"d\": [{\"a\": 1}, {\"a\": 2}]}";
  const nlohmann::json doc = ReadJsonFile(fine);
  EXPECT_EQ(doc.at("d").at(1).at("a"), 2);
}

}  // namespace
}  // namespace adb
