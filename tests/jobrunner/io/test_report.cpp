// The report page's encoders: base64 (the figures' data: URIs) against the
// test vectors of RFC 4648, section 10, and HTML escaping of every special
// character.
#include <gtest/gtest.h>

#include <string>

#include "io/html.hpp"

namespace rodflow::jobrunner {
namespace {

TEST(Base64, Rfc4648Vectors) {
  EXPECT_EQ(base64_encode(""), "");
  EXPECT_EQ(base64_encode("f"), "Zg==");
  EXPECT_EQ(base64_encode("fo"), "Zm8=");
  EXPECT_EQ(base64_encode("foo"), "Zm9v");
  EXPECT_EQ(base64_encode("foob"), "Zm9vYg==");
  EXPECT_EQ(base64_encode("fooba"), "Zm9vYmE=");
  EXPECT_EQ(base64_encode("foobar"), "Zm9vYmFy");
}

TEST(Base64, HighBytesUseTheLastTwoLetters) {
  // 00000000 11111111 11111110 -> 000000 001111 111111 111110 = A P / +
  EXPECT_EQ(base64_encode(std::string("\x00\xff\xfe", 3)), "AP/+");
  // A NUL byte alone: 000000 00(0000) -> "AA=="
  EXPECT_EQ(base64_encode(std::string(1, '\0')), "AA==");
}

TEST(HtmlEscape, SpecialCharactersAndControlBytes) {
  EXPECT_EQ(html_escape("<script>alert('x') & \"y\"</script>"),
            "&lt;script&gt;alert(&#39;x&#39;) &amp; &quot;y&quot;&lt;/script&gt;");
  EXPECT_EQ(html_escape("a\tb\nc\rd"), "a\tb\nc\rd");
  EXPECT_EQ(html_escape(std::string("x\x01y\x7f", 4)), "x\\x01y\\x7f");
  EXPECT_EQ(html_escape("\xc2\xb1 1e-3"), "\xc2\xb1 1e-3");  // UTF-8 kept as it is
  EXPECT_EQ(html_escape("&amp;"), "&amp;amp;");              // escaped once more, as text
}

}  // namespace
}  // namespace rodflow::jobrunner
