#include "common/terminal.h"

#include <cstdio>

namespace adb {

namespace {

// the escaping of TerminalSafe; `lines` keeps line breaks and tabs as they are
std::string Escape(std::string_view text, bool lines) {
  std::string out;
  out.reserve(text.size());
  char buf[8];
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == '\n') {
      out += lines ? "\n" : "\\n";
    } else if (c == '\t') {
      out += lines ? "\t" : "\\t";
    } else if (c < 0x20 || c == 0x7f) {
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else if (c == 0xc2 && i + 1 < text.size() &&
               static_cast<unsigned char>(text[i + 1]) >= 0x80 &&
               static_cast<unsigned char>(text[i + 1]) <= 0x9f) {
      // a C1 control in UTF-8
      std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned char>(text[i + 1]));
      out += buf;
      ++i;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

}  // namespace

std::string TerminalSafe(std::string_view text) { return Escape(text, false); }

std::string TerminalSafeLines(std::string_view text) { return Escape(text, true); }

std::string EscapeMarkdown(std::string_view text) {
  std::string out;
  for (const char ch : text) {
    switch (ch) {
      case '|':
      case '\\':
      case '[':
      case ']':
      case '`':
        out += '\\';
        out += ch;
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '\n':
      case '\r':
        out += ' ';
        break;
      default:
        out += ch;
    }
  }
  return TerminalSafe(out);
}

std::string MarkdownCode(std::string_view text) {
  std::string s(text);
  for (char& ch : s) {
    if (ch == '`' || ch == '\n' || ch == '\r') ch = '\'';
  }
  std::string out = "`";
  out.append(TerminalSafe(s));
  out.push_back('`');
  return out;
}

}  // namespace adb
