// Tests for common/terminal.cc.

#include "common/terminal.h"

#include <gtest/gtest.h>

namespace adb {
namespace {

TEST(TerminalSafeTest, EscapesControlCharactersAndKeepsTheRest) {
  // an operating-system command (retitle) and a clear-screen sequence
  EXPECT_EQ(TerminalSafe("a\x1b]0;PWNED\a\x1b[2Jb"), "a\\x1b]0;PWNED\\x07\\x1b[2Jb");
  EXPECT_EQ(TerminalSafe("line\nnext\ttab\r\x7f"), "line\\nnext\\ttab\\x0d\\x7f");
  EXPECT_EQ(TerminalSafe(std::string_view("nul\0end", 7)), "nul\\x00end");
  // C1 controls (CSI as U+009B) escaped; other UTF-8 kept
  EXPECT_EQ(TerminalSafe("x\xc2\x9b"
                         "2J"),
            "x\\u009b2J");
  EXPECT_EQ(TerminalSafe("m\xc2\xb2 \xe2\x80\xa8 caf\xc3\xa9"),
            "m\xc2\xb2 \xe2\x80\xa8 caf\xc3\xa9");
  EXPECT_EQ(TerminalSafe("plain label [k=1]"), "plain label [k=1]");
  EXPECT_EQ(TerminalSafe(""), "");
}

TEST(TerminalSafeTest, LinesKeepTheirBreaksAndLoseTheirEscapes) {
  EXPECT_EQ(TerminalSafeLines("a\x1b[2J\nb\tc\r"), "a\\x1b[2J\nb\tc\\x0d");
}

TEST(EscapeMarkdownTest, MakesNoLinkImageCodeSpanOrControlCharacter) {
  // a link (or an image) of a label is not live: its brackets are escaped
  EXPECT_EQ(EscapeMarkdown("[x](javascript:alert(1))"), "\\[x\\](javascript:alert(1))");
  EXPECT_EQ(EscapeMarkdown("![i](http://e/x.png)"), "!\\[i\\](http://e/x.png)");
  EXPECT_EQ(EscapeMarkdown("<javascript:x> a|b `c` \\"), "&lt;javascript:x&gt; a\\|b \\`c\\` \\\\");
  EXPECT_EQ(EscapeMarkdown("evil\x1b]0;T\a\nnext"), "evil\\x1b\\]0;T\\x07 next");
  EXPECT_EQ(MarkdownCode("a`b\x1b[2J"), "`a'b\\x1b[2J`");
}

}  // namespace
}  // namespace adb
