// Tests for report/page.cc.

#include "report/page.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "common/config_error.h"
#include "common/json_io.h"

namespace adb::report {
namespace {

namespace fs = std::filesystem;

PageAssets FakeAssets() {
  PageAssets a;
  a.template_html =
      "<title>{{title}}</title><style>{{css}}</style>{{intro}}<nav>{{nav}}</nav>{{body}}"
      "<script id=\"adb-specs\" data-count=\"{{chart_count}}\">{{specs}}</script>"
      "<script>{{vega}}</script><script>{{vega_lite}}</script><script>{{vega_embed}}</script>"
      "<script>{{js}}</script><footer>{{versions}}</footer>";
  a.css = "body{}";
  a.js = "var s = '</script>';";
  a.vega = "VEGA{{title}}";  // a placeholder inside a value is left alone
  a.vega_lite = "VL";
  a.vega_embed = "VE";
  a.versions = "vega 1";
  return a;
}

// the JSON text of the element <script id="adb-specs" ...>...</script>
nlohmann::json SpecsOf(const std::string& html) {
  const std::size_t tag = html.find("id=\"adb-specs\"");
  const std::size_t open = html.find('>', tag) + 1;
  const std::size_t close = html.find("</script>", open);
  return nlohmann::json::parse(html.substr(open, close - open));
}

TEST(PageTest, RendersSectionsChartsAndInlinedAssets) {
  Page page("Results <1>");
  nlohmann::json spec = {{"mark", "point"}, {"data", {{"values", {{{"x", "</script>"}}}}}}};
  const std::string fig = page.Chart(spec, "a <b>caption</b>");
  EXPECT_NE(fig.find("data-chart=\"0\""), std::string::npos);
  EXPECT_NE(fig.find("<figcaption>a <b>caption</b></figcaption>"), std::string::npos);
  page.AddSection("one", "First & only", "<p>hello</p>" + fig);
  EXPECT_EQ(page.chart_count(), 1);

  const std::string html = page.Render(FakeAssets());
  EXPECT_NE(html.find("<title>Results &lt;1&gt;</title>"), std::string::npos);
  EXPECT_NE(html.find("<section id=\"one\"><h2>First &amp; only</h2>"), std::string::npos);
  EXPECT_NE(html.find("<a href=\"#one\">First &amp; only</a>"), std::string::npos);
  EXPECT_NE(html.find("VEGA{{title}}"), std::string::npos);
  EXPECT_NE(html.find("data-count=\"1\""), std::string::npos);
  // nothing inlined can close a script element early
  EXPECT_EQ(html.find("'</script>'"), std::string::npos);
  EXPECT_NE(html.find("'<\\/script>'"), std::string::npos);
  // the specification survives the round trip, strings with '<' included
  const nlohmann::json specs = SpecsOf(html);
  ASSERT_EQ(specs.size(), 1u);
  EXPECT_EQ(specs[0], spec);
}

TEST(PageTest, UnknownPlaceholderIsAnError) {
  PageAssets a = FakeAssets();
  a.template_html += "{{nope}}";
  EXPECT_THROW(Page("x").Render(a), ConfigError);
}

TEST(PageTest, EscapeHtml) {
  EXPECT_EQ(EscapeHtml("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&#39;");
  EXPECT_EQ(ScriptSafeJson(nlohmann::json("</script>")), "\"\\u003c/script>\"");
  // the line and paragraph separators, which end a line in older JavaScript, escaped; other
  // multi-byte characters (here U+2027 and an e acute) as they are
  EXPECT_EQ(ScriptSafeJson(nlohmann::json("a\u2028b\u2029c\u2027\u00e9")),
            "\"a\\u2028b\\u2029c\u2027\u00e9\"");
  // in chart specs they become spaces, in data and sort values alike
  const nlohmann::json spec = {{"data", {{"values", {{{"load", "x\u2028y"}}}}}},
                               {"sort", {"x\u2028y", "z\u2029"}},
                               {"n", 3}};
  const nlohmann::json want = {
      {"data", {{"values", {{{"load", "x y"}}}}}}, {"sort", {"x y", "z "}}, {"n", 3}};
  EXPECT_EQ(WithoutLineSeparators(spec), want);
}

TEST(PageTest, MissingNodeModulesSaysToRunSetup) {
  const fs::path dir = fs::temp_directory_path() / "adb_page_test_reports";
  fs::remove_all(dir);
  fs::create_directories(dir);
  try {
    LoadPageAssets(dir);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("ci/setup.sh"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("vega.min.js"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
  EXPECT_THROW(LoadPageAssets(dir), ConfigError);
}

// A page with the real front end (reports/ and its node_modules), written for the browser test
// (tests/report/CMakeLists.txt: report_page_browser).
TEST(PageTest, WritesSamplePageWithRealAssets) {
  const char* out = std::getenv("ADB_PAGE_SAMPLE_DIR");
  const fs::path dir =
      out != nullptr ? fs::path(out) : fs::temp_directory_path() / "adb_page_sample";
  const PageAssets assets = LoadPageAssets(DefaultReportsDir());
  EXPECT_NE(assets.versions.find("vega-lite 6."), std::string::npos) << assets.versions;
  Page page("Sample page");
  nlohmann::json values = nlohmann::json::array();
  for (int i = 0; i < 20; ++i) values.push_back({{"x", i}, {"y", i * i}, {"s", i % 2 ? "a" : "b"}});
  const nlohmann::json line = {{"$schema", "https://vega.github.io/schema/vega-lite/v6.json"},
                               {"data", {{"values", values}}},
                               {"mark", {{"type", "line"}, {"point", true}, {"tooltip", true}}},
                               {"encoding",
                                {{"x", {{"field", "x"}, {"type", "quantitative"}}},
                                 {"y", {{"field", "y"}, {"type", "quantitative"}}},
                                 {"color", {{"field", "s"}, {"type", "nominal"}}}}}};
  nlohmann::json bars = line;
  bars["mark"] = {{"type", "bar"}, {"tooltip", true}};
  bars["encoding"]["x"]["type"] = "ordinal";
  page.AddSection("a", "Lines", page.Chart(line, "y = x squared"));
  page.AddSection("b", "Bars", page.Chart(bars));
  page.Write(dir, assets);
  const std::string html = ReadTextFile(dir / "index.html");
  EXPECT_EQ(SpecsOf(html).size(), 2u);
  EXPECT_GT(html.size(), 500000u);  // the three libraries are inside
  EXPECT_EQ(html.find("sourceMappingURL"), std::string::npos);
}

}  // namespace
}  // namespace adb::report
