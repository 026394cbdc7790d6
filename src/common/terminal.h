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

/// `text` made safe for a Markdown table cell: `|` escaped, `<`, `>` and `&` as entities, line
/// breaks as spaces.
std::string EscapeMarkdown(std::string_view text);

}  // namespace adb
