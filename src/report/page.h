#pragma once

/// @file
/// Self-contained HTML pages with Vega-Lite charts: one index.html that opens from file:// with
/// no network. The page template, its CSS and JavaScript come from the source tree's `reports/`
/// directory, vega, vega-lite and vega-embed from `reports/node_modules` (installed by
/// `ci/setup.sh` with `npm ci`); all of it is inlined into the page, and so are the charts'
/// specifications with their data.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace adb::report {

/// The text of everything a page inlines, read from a `reports/` directory.
struct PageAssets {
  std::string template_html;  ///< reports/page.html with {{...}} placeholders
  std::string css;            ///< reports/report.css
  std::string js;             ///< reports/report.js: embeds the charts, records their state
  std::string vega;           ///< vega.min.js
  std::string vega_lite;      ///< vega-lite.min.js
  std::string vega_embed;     ///< vega-embed.min.js
  std::string versions;       ///< "vega 6.4.0, vega-lite 6.5.0, vega-embed 7.3.0"
};

/// The `reports/` directory: $ADB_REPORTS_DIR when set, else the source tree's `reports/` (the
/// binary reads its front end at run time, so the build never needs npm).
std::filesystem::path DefaultReportsDir();

/// Reads the page assets from `reports_dir`.
/// @throws std::exception (ConfigError) naming the missing file; a missing node_modules says to
///         run ci/setup.sh.
PageAssets LoadPageAssets(const std::filesystem::path& reports_dir);

/// `text` with &, <, >, " and ' replaced by HTML entities.
std::string EscapeHtml(std::string_view text);

/// `spec` as JSON text that is safe inside a <script> element ('<' written as \u003c, the line
/// and paragraph separators U+2028 and U+2029 as \u2028 and \u2029).
std::string ScriptSafeJson(const nlohmann::json& spec);

/// `spec` with the line and paragraph separators (U+2028, U+2029) in its strings replaced by
/// spaces: vega builds expressions from data values (a nominal axis's sort order, for one) and
/// its expression parser rejects them however the JSON writes them. Data and sort values are
/// replaced alike, so they still match; tables keep the labels as they are.
nlohmann::json WithoutLineSeparators(nlohmann::json spec);

/// One page being assembled: sections of HTML in order, with charts placed in them.
///
///     Page page("adaptbench report");
///     std::string html = "<p>...</p>" + page.Chart(spec, "learning curves");
///     page.AddSection("curves", "Learning curves", html);
///     page.Write(out_dir, LoadPageAssets(DefaultReportsDir()));
class Page {
 public:
  explicit Page(std::string title) : title_(std::move(title)) {}

  /// Registers a Vega-Lite specification (data inline) and returns the HTML that places it: a
  /// <figure class="chart"> with an empty <div data-chart="N"> that the page's script fills,
  /// and `caption` (HTML) below it. Insert the returned HTML into a section.
  std::string Chart(nlohmann::json spec, std::string_view caption_html = "");

  /// Appends a section: <section id="id"><h2>heading</h2>html</section>, listed in the page's
  /// table of contents. `heading` is plain text (escaped); `html` is inserted as is.
  void AddSection(std::string id, std::string heading, std::string html);

  /// HTML placed above the sections (below the title), e.g. a one-line description.
  void SetIntro(std::string html) { intro_ = std::move(html); }

  /// The number of charts registered so far.
  int chart_count() const { return static_cast<int>(specs_.size()); }
  const std::vector<nlohmann::json>& specs() const { return specs_; }

  /// The whole page as one HTML document.
  std::string Render(const PageAssets& assets) const;

  /// Writes Render() to `dir`/index.html atomically (creating `dir`).
  /// @throws std::exception if the file cannot be written.
  void Write(const std::filesystem::path& dir, const PageAssets& assets) const;

 private:
  struct Section {
    std::string id;
    std::string heading;
    std::string html;
  };
  std::string title_;
  std::string intro_;
  std::vector<Section> sections_;
  std::vector<nlohmann::json> specs_;
};

}  // namespace adb::report
