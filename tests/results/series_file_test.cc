// Tests for results/series_file.h: the series files' coding, bit-exact, and the checks on read.

#include "results/series_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>

#include "common/config_error.h"
#include "common/json_io.h"
#include "common/rng.h"

namespace adb::results {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::uint64_t Bits(double x) {
  std::uint64_t u = 0;
  std::memcpy(&u, &x, sizeof u);
  return u;
}

// a series like an episode's: smooth and noisy columns, per-joint arrays, integers, estimates
json SampleSeries() {
  Rng rng(7, "series_file_test");
  json t = json::array(), e = json::array(), ctx = json::array(), q = json::array();
  for (int j = 0; j < 3; ++j) q.push_back(json::array());
  for (int i = 0; i < 500; ++i) {
    t.push_back(0.064 * i);
    e.push_back(1e-3 * rng.Gaussian() + 1e-4 * std::sin(0.01 * i));
    ctx.push_back(i < 250 ? 0 : 1);
    for (int j = 0; j < 3; ++j) q[j].push_back(std::sin(0.02 * i + j) + 1e-9 * rng.Gaussian());
  }
  json s = {{"t", t}, {"tracking_error_rms", e}, {"context", ctx}, {"q", q}};
  s["edge"] = {-0.0,
               0.0,
               std::numeric_limits<double>::denorm_min(),
               std::numeric_limits<double>::max(),
               -std::numeric_limits<double>::max(),
               1e-310,
               0.1};
  s["mixed"] = json::array({1, -2, 3.5, nullptr, true, "x", json::array({1.0, 2.0})});
  s["unsigned"] =
      json::array({std::uint64_t{0}, std::numeric_limits<std::uint64_t>::max(), std::uint64_t{5}});
  s["signed"] = json::array({std::numeric_limits<std::int64_t>::min(), std::int64_t{0},
                             std::numeric_limits<std::int64_t>::max(), std::int64_t{-1}});
  s["estimates"] = {{"mass", {{"unit", "kg"}, {"estimate", t}, {"truth", nullptr}}}};
  s["empty"] = json::array();
  s["posterior"] = json::array({json::array({0.9, 0.1}), json::array({0.2, 0.8})});
  return s;
}

// every number of the same JSON type and, for doubles, the same bits
void ExpectIdentical(const json& a, const json& b, const std::string& path = "") {
  ASSERT_EQ(a.type(), b.type()) << path;
  if (a.is_object()) {
    ASSERT_EQ(a.size(), b.size()) << path;
    for (const auto& [k, v] : a.items()) {
      ASSERT_TRUE(b.contains(k)) << path << "/" << k;
      ExpectIdentical(v, b.at(k), path + "/" + k);
    }
  } else if (a.is_array()) {
    ASSERT_EQ(a.size(), b.size()) << path;
    for (std::size_t i = 0; i < a.size(); ++i) {
      ExpectIdentical(a[i], b[i], path + "/" + std::to_string(i));
    }
  } else if (a.is_number_float()) {
    EXPECT_EQ(Bits(a.get<double>()), Bits(b.get<double>())) << path;
  } else {
    EXPECT_EQ(a, b) << path;
  }
}

std::string ErrorOf(const std::string& bytes, const std::string& file = "c.series") {
  try {
    DecodeSeries(bytes, file);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(SeriesFile, RoundTripIsBitExactAndKeepsTypes) {
  const json s = SampleSeries();
  const std::string bytes = EncodeSeries(s);
  const json back = DecodeSeries(bytes, "c.series");
  ExpectIdentical(s, back);
  EXPECT_EQ(back.dump(), s.dump());
  // the JSON of the decoded series parses to the same text: what the report embeds is unchanged
  EXPECT_EQ(json::parse(s.dump()).dump(), json::parse(back.dump()).dump());
  // smaller than the JSON text it replaces
  EXPECT_LT(bytes.size(), s.dump().size() / 2);
  EXPECT_EQ(EncodeSeries(s), bytes) << "the coding is deterministic";
}

TEST(SeriesFile, ParsedJsonRoundTripsToo) {
  // numbers parsed from JSON text: unsigned integers and doubles, as an old cell's series
  const json s = json::parse(R"({"t": [0.0, 0.5, 1.0], "context": [0, 0, 1], "x": [-1, 2]})");
  const json back = DecodeSeries(EncodeSeries(s), "c.series");
  ExpectIdentical(s, back);
}

TEST(SeriesFile, NonFiniteDoublesBecomeNullAsInJson) {
  const json s = {{"x", {1.0, std::numeric_limits<double>::quiet_NaN(), 2.0}},
                  {"y", std::numeric_limits<double>::infinity()}};
  const json back = DecodeSeries(EncodeSeries(s), "c.series");
  EXPECT_EQ(back.dump(), s.dump());  // nlohmann writes NaN and infinity as null
  EXPECT_TRUE(back["x"][1].is_null());
}

TEST(SeriesFile, CorruptHeaderOrTruncatedFileIsRefusedWithTheFileName) {
  const std::string good = EncodeSeries(SampleSeries());
  EXPECT_EQ(ErrorOf(good.substr(0, 20), "cells/a.series"),
            "cells/a.series: not a series file: 20 bytes, shorter than its header (truncated?)");
  std::string bad = good;
  bad[0] = 'X';
  EXPECT_EQ(ErrorOf(bad), "c.series: not a series file (no ADBSERIE magic)");
  bad = good;
  bad[8] = 2;  // the version, without fixing the header's checksum
  EXPECT_EQ(ErrorOf(bad), "c.series: corrupt series file header (checksum)");
  EXPECT_NE(ErrorOf(good.substr(0, good.size() - 1)).find("c.series: the header says"),
            std::string::npos);
  bad = good;
  bad[good.size() / 2] ^= 0x10;
  EXPECT_EQ(ErrorOf(bad), "c.series: corrupt series file (payload checksum)");
  EXPECT_EQ(ErrorOf(good), "no error");
}

TEST(SeriesFile, AnotherVersionIsRefused) {
  std::string bytes = EncodeSeries(json::object());
  bytes[8] = 9;
  // a header made consistent by hand: its checksum recomputed
  const std::string hex = Crc32Hex(bytes.substr(0, 36));
  const std::uint32_t crc = static_cast<std::uint32_t>(std::stoul(hex, nullptr, 16));
  for (int b = 0; b < 4; ++b) bytes[36 + b] = static_cast<char>(crc >> (8 * b));
  EXPECT_EQ(ErrorOf(bytes),
            "c.series: series format version 9 is not supported (this adaptbench reads version "
            "1)");
}

class SeriesCellFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("adb_series_file_test_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "cells");
    fs::create_directories(dir_ / "copy");
  }
  void TearDown() override { fs::remove_all(dir_); }
  CellDocument Cell() const {
    CellDocument d;
    d.id = "00000000000000aa";
    d.labels = {"arm3", "pd", "a", "0"};
    d.config = {{"robot", json::object()},
                {"method", json::object()},
                {"load", json::object()},
                {"noise", json::object()},
                {"episode", json::object()}};
    d.metrics = {{"summary", {{"nmse", 0.5}}}};
    d.series = SampleSeries();
    d.meta = {{"adaptbench_version", "0"}, {"compiler", ""},   {"cxx_flags", ""},
              {"build_type", ""},          {"start_time", ""}, {"git", json::object()},
              {"host", nullptr},           {"duration_s", 0.0}};
    return d;
  }
  fs::path dir_;
};

TEST_F(SeriesCellFiles, TheCellNamesItsSeriesFileAndReadsBackTheSeries) {
  CellDocument d = Cell();
  const std::string text = WriteCellFiles(dir_ / "cells", &d);
  const fs::path cell_file = dir_ / "cells" / "00000000000000aa.json";
  const json doc = ReadJsonFile(cell_file);
  EXPECT_FALSE(doc.contains("series"));
  ASSERT_TRUE(doc.contains("series_file"));
  EXPECT_EQ(doc["series_file"]["name"], "00000000000000aa.series");
  EXPECT_EQ(doc["series_file"]["bytes"], fs::file_size(dir_ / "cells" / "00000000000000aa.series"));
  EXPECT_EQ(doc["series_file"]["crc32"].get<std::string>().size(), 8u);
  EXPECT_TRUE(ValidateCell(doc).empty()) << ValidateCell(doc).front();
  const CellDocument read = CellDocument::FromJson(doc, cell_file.string());
  ExpectIdentical(LoadSeries(cell_file, read), SampleSeries());
  EXPECT_EQ(text, ReadTextFile(cell_file));

  // a copy carries both files
  CopyCellFiles(cell_file, read, dir_ / "copy");
  const fs::path copied = dir_ / "copy" / "00000000000000aa.json";
  ExpectIdentical(LoadSeries(copied, CellDocument::FromJson(ReadJsonFile(copied), "c")),
                  SampleSeries());
  EXPECT_TRUE(SameSeries(cell_file, read, copied, read));
}

TEST_F(SeriesCellFiles, AMissingReplacedOrTruncatedSeriesFileIsAnErrorNamingIt) {
  CellDocument d = Cell();
  WriteCellFiles(dir_ / "cells", &d);
  const fs::path cell_file = dir_ / "cells" / "00000000000000aa.json";
  const fs::path series = dir_ / "cells" / "00000000000000aa.series";
  const std::string bytes = ReadTextFile(series);
  const auto error = [&] {
    try {
      LoadSeries(cell_file, d);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  WriteFileAtomic(series, bytes.substr(0, bytes.size() - 10));
  EXPECT_EQ(error(), series.string() + ": " + std::to_string(bytes.size() - 10) +
                         " bytes, the cell records " + std::to_string(bytes.size()) +
                         " (truncated or replaced?)");
  CellDocument other = Cell();
  other.series["t"][0] = 1.0;
  WriteFileAtomic(series, EncodeSeries(other.series));
  EXPECT_NE(error().find(series.string() + ": "), std::string::npos);
  fs::remove(series);
  EXPECT_EQ(error(), series.string() + ": missing: " + cell_file.string() + " names it");
  EXPECT_THROW(CheckSeriesFile(cell_file, d), ConfigError);
}

TEST_F(SeriesCellFiles, ACellWithSeriesInlineStillReads) {
  const CellDocument d = Cell();
  const json doc = d.ToJson();
  EXPECT_TRUE(doc.contains("series"));
  EXPECT_TRUE(ValidateCell(doc).empty());
  ExpectIdentical(LoadSeries(dir_ / "cells" / "x.json", d), SampleSeries());
  json both = doc;
  both["series_file"] = {{"name", "x.series"}, {"bytes", 1}, {"crc32", "00000000"}};
  ASSERT_FALSE(ValidateCell(both).empty());
  EXPECT_EQ(ValidateCell(both).front(),
            "/series: must be absent when the cell names a series_file");
  json bad = doc;
  bad.erase("series");
  bad["series_file"] = {{"name", "../x.series"}, {"bytes", 1}, {"crc32", "0000000g"}};
  ASSERT_EQ(ValidateCell(bad).size(), 2u);
  EXPECT_EQ(ValidateCell(bad)[1],
            "/series_file/crc32: must be 8 lowercase hex digits, got \"0000000g\"");
}

}  // namespace
}  // namespace adb::results
