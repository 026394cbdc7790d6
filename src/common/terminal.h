#pragma once

/// @file
/// Text that goes to a terminal: labels and messages come from sweep files and may hold
/// control characters (an escape sequence would retitle or clear the terminal).

#include <string>
#include <string_view>

namespace adb {

/// `text` with every control character escaped: C0 controls (U+0000–U+001F) and DEL as
/// `\xNN`, except that `\n` and `\t` become `\n` and `\t`; C1 controls (U+0080–U+009F, UTF-8
/// `C2 80`–`C2 9F`) as `\u00NN`. Everything else, other UTF-8 included, is kept.
std::string TerminalSafe(std::string_view text);

/// TerminalSafe for text of several lines: the same, but a line break (`\n`) and a tab stay.
std::string TerminalSafeLines(std::string_view text);

/// `text` made safe for Markdown, inline or in a table cell: `|`, `\\`, `[`, `]` and `` ` ``
/// escaped with a backslash (so that no link, image or code span is made of a label), `<`,
/// `>` and `&` as entities (no HTML, no autolink), line breaks as spaces and other control
/// characters escaped as TerminalSafe does.
std::string EscapeMarkdown(std::string_view text);

/// `text` as a Markdown code span: backquoted, its own backquotes and line breaks as `'`,
/// control characters escaped as TerminalSafe does.
std::string MarkdownCode(std::string_view text);

}  // namespace adb
