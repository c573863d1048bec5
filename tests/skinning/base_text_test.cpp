// skinning/base's text utilities: integers that never wrap, names safe for a terminal.
#include <gtest/gtest.h>

#include <string>

#include "skinning/base/parse_integer.h"
#include "skinning/base/printable.h"

namespace skinray {
namespace {

TEST(ParseInteger, ReadsWholeNumbersInRangeAndNothingElse) {
  EXPECT_EQ(parse_integer("640", 1, 16384), 640);
  EXPECT_EQ(parse_integer("-3", -5, 5), -3);
  EXPECT_EQ(parse_integer("16384", 1, 16384), 16384);
  // 2^32 + 1 read as a 32-bit int would be 1.
  for (const char* text : {"4294967297", "18446744073709551617", "99999999999999999999999", "0",
                           "16385", "", " 5", "5 ", "+5", "5x", "0x10", "1e3", "-"})
    EXPECT_FALSE(parse_integer(text, 1, 16384)) << text;
}

TEST(Printable, EscapesControlCharactersAndKeepsTheRestOfUtf8) {
  EXPECT_EQ(printable("plain name"), "plain name");
  EXPECT_EQ(printable("caf\xc3\xa9 \xe6\x97\xa5 \xf0\x9f\x98\x80"),
            "caf\xc3\xa9 \xe6\x97\xa5 \xf0\x9f\x98\x80");
  // OSC retitling the terminal, SGR recolouring it, a bell, a newline, DEL.
  EXPECT_EQ(printable("a\x1b]0;title\x07"
                      "b\x1b[31mc\nd\x7f"),
            "a\\x1b]0;title\\x07b\\x1b[31mc\\x0ad\\x7f");
  // C1 controls in UTF-8 (U+009B is CSI) and bytes that are not UTF-8.
  EXPECT_EQ(printable("x\xc2\x9b"
                      "1m"),
            "x\\x9b1m");
  EXPECT_EQ(printable("\x9b\xff\xc3"), "\\x9b\\xff\\xc3");
  EXPECT_EQ(printable("\xc0\xaf"), "\\xc0\\xaf");                    // overlong '/'
  EXPECT_EQ(printable("\xed\xa0\x80"), "\\xed\\xa0\\x80");           // a surrogate
  EXPECT_EQ(printable("\xe0\x80\xaf"), "\\xe0\\x80\\xaf");           // overlong, 3 bytes
  EXPECT_EQ(printable("\xf4\x90\x80\x80"), "\\xf4\\x90\\x80\\x80");  // past U+10FFFF
  EXPECT_EQ(printable("\xf4\x8f\xbf\xbf"), "\xf4\x8f\xbf\xbf");      // U+10FFFF itself
}

}  // namespace
}  // namespace skinray
