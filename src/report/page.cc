// Self-contained HTML pages: the template, CSS, JavaScript and the Vega libraries inlined.

#include "report/page.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <utility>

#include "common/build_info.h"
#include "common/config_error.h"
#include "common/json_io.h"

namespace adb::report {
namespace fs = std::filesystem;

namespace {

// a library's minified browser build, without its source-map comment (the map is not copied)
std::string ReadLibrary(const fs::path& file) {
  std::string text = ReadTextFile(file);
  const std::size_t map = text.rfind("//# sourceMappingURL=");
  if (map != std::string::npos) {
    const std::size_t eol = std::min(text.find('\n', map), text.size());
    if (text.find_first_not_of(" \t\r\n", eol) == std::string::npos) text.resize(map);
  }
  return text;
}

// text safe inside <script>: a literal "</script" or "<!--" would end or confuse the element
std::string ScriptSafe(std::string text) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '<' &&
        (text.compare(i, 8, "</script") == 0 || text.compare(i, 4, "<!--") == 0)) {
      out += "<\\";
      out += text[i + 1];
      ++i;
      continue;
    }
    out += text[i];
  }
  return out;
}

// replaces each {{name}} in `tmpl` by values.at(name) in one pass (values are not rescanned)
std::string Fill(const std::string& tmpl, const std::map<std::string, std::string>& values,
                 const std::string& file) {
  std::string out;
  std::size_t pos = 0;
  while (true) {
    const std::size_t open = tmpl.find("{{", pos);
    if (open == std::string::npos) break;
    const std::size_t close = tmpl.find("}}", open);
    if (close == std::string::npos) break;
    const std::string name = tmpl.substr(open + 2, close - open - 2);
    const auto it = values.find(name);
    if (it == values.end()) throw ConfigError(file, "{{" + name + "}}", "unknown placeholder");
    out.append(tmpl, pos, open - pos);
    out += it->second;
    pos = close + 2;
  }
  out.append(tmpl, pos);
  return out;
}

}  // namespace

fs::path DefaultReportsDir() {
  if (const char* env = std::getenv("ADB_REPORTS_DIR"); env != nullptr && *env != '\0') return env;
  return fs::path(build::SourceDir()) / "reports";
}

PageAssets LoadPageAssets(const fs::path& reports_dir) {
  if (!fs::is_directory(reports_dir)) {
    throw ConfigError(reports_dir.string(), "",
                      "the report front end is missing (set ADB_REPORTS_DIR to the source tree's "
                      "reports/ directory)");
  }
  const fs::path modules = reports_dir / "node_modules";
  struct Lib {
    const char* package;
    const char* file;
    std::string PageAssets::*field;
  };
  const Lib libs[] = {{"vega", "build/vega.min.js", &PageAssets::vega},
                      {"vega-lite", "build/vega-lite.min.js", &PageAssets::vega_lite},
                      {"vega-embed", "build/vega-embed.min.js", &PageAssets::vega_embed}};
  PageAssets a;
  for (const Lib& lib : libs) {
    const fs::path file = modules / lib.package / lib.file;
    if (!fs::is_regular_file(file)) {
      throw ConfigError(file.string(), "",
                        std::string("missing: the report's JavaScript libraries are not installed; "
                                    "run ci/setup.sh (it runs 'npm ci' in ") +
                            reports_dir.string() + ")");
    }
    a.*lib.field = ReadLibrary(file);
    const nlohmann::json pkg = ReadJsonFile(modules / lib.package / "package.json");
    if (!a.versions.empty()) a.versions += ", ";
    a.versions += std::string(lib.package) + " " + pkg.value("version", std::string("?"));
  }
  a.template_html = ReadTextFile(reports_dir / "page.html");
  a.css = ReadTextFile(reports_dir / "report.css");
  a.js = ReadTextFile(reports_dir / "report.js");
  return a;
}

std::string EscapeHtml(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string ScriptSafeJson(const nlohmann::json& spec) {
  // '<' occurs in JSON text only inside strings, where \u003c means the same character
  const std::string text = spec.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  // U+2028 and U+2029 (line and paragraph separators) end a line in older JavaScript engines:
  // inside a string they are written \u2028, \u2029
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '<') {
      out += "\\u003c";
    } else if (c == '\xE2' && i + 2 < text.size() && text[i + 1] == '\x80' &&
               (text[i + 2] == '\xA8' || text[i + 2] == '\xA9')) {
      out += text[i + 2] == '\xA8' ? "\\u2028" : "\\u2029";
      i += 2;
    } else {
      out += c;
    }
  }
  return out;
}

nlohmann::json WithoutLineSeparators(nlohmann::json spec) {
  if (spec.is_string()) {
    std::string& s = spec.get_ref<std::string&>();
    for (std::size_t i = 0; i + 2 < s.size(); ++i) {
      if (s[i] == '\xE2' && s[i + 1] == '\x80' && (s[i + 2] == '\xA8' || s[i + 2] == '\xA9')) {
        s.replace(i, 3, " ");
      }
    }
  } else if (spec.is_structured()) {
    for (auto& v : spec) v = WithoutLineSeparators(std::move(v));
  }
  return spec;
}

std::string Page::Chart(nlohmann::json spec, std::string_view caption_html) {
  const int n = chart_count();
  specs_.push_back(WithoutLineSeparators(std::move(spec)));
  std::string html =
      "<figure class=\"chart\"><div class=\"vis\" data-chart=\"" + std::to_string(n) + "\"></div>";
  if (!caption_html.empty()) {
    html += "<figcaption>";
    html += caption_html;
    html += "</figcaption>";
  }
  html += "</figure>\n";
  return html;
}

void Page::AddSection(std::string id, std::string heading, std::string html) {
  sections_.push_back({std::move(id), std::move(heading), std::move(html)});
}

std::string Page::Render(const PageAssets& assets) const {
  std::string nav;
  std::string body;
  for (const Section& s : sections_) {
    const std::string id = EscapeHtml(s.id);
    nav += "<li><a href=\"#" + id + "\">" + EscapeHtml(s.heading) + "</a></li>";
    body += "<section id=\"" + id + "\"><h2>" + EscapeHtml(s.heading) + "</h2>\n" + s.html +
            "</section>\n";
  }
  nlohmann::json specs = nlohmann::json::array();
  for (const nlohmann::json& s : specs_) specs.push_back(s);
  const std::map<std::string, std::string> values = {
      {"title", EscapeHtml(title_)},
      {"intro", intro_},
      {"nav", nav},
      {"body", body},
      {"css", assets.css},
      {"js", ScriptSafe(assets.js)},
      {"vega", ScriptSafe(assets.vega)},
      {"vega_lite", ScriptSafe(assets.vega_lite)},
      {"vega_embed", ScriptSafe(assets.vega_embed)},
      {"versions", EscapeHtml(assets.versions)},
      {"chart_count", std::to_string(specs_.size())},
      {"specs", ScriptSafeJson(specs)},
  };
  return Fill(assets.template_html, values, "reports/page.html");
}

void Page::Write(const fs::path& dir, const PageAssets& assets) const {
  fs::create_directories(dir);
  WriteFileAtomic(dir / "index.html", Render(assets));
}

}  // namespace adb::report
