// Base64: the RFC 4648 test vectors, every byte value, and the texts a strict decoder refuses.
#include <catch2/catch.hpp>
#include <string>
#include <vector>

#include "api/wire/base64.h"

using unisat::api::base64_decode;
using unisat::api::base64_encode;

TEST_CASE("the RFC 4648 section 10 test vectors", "[base64]") {
  const std::pair<const char*, const char*> vectors[] = {{"", ""},
                                                         {"f", "Zg=="},
                                                         {"fo", "Zm8="},
                                                         {"foo", "Zm9v"},
                                                         {"foob", "Zm9vYg=="},
                                                         {"fooba", "Zm9vYmE="},
                                                         {"foobar", "Zm9vYmFy"}};
  for (const auto& [bytes, text] : vectors) {
    CHECK(base64_encode(bytes) == text);
    const auto back = base64_decode(text);
    REQUIRE(back);
    CHECK(*back == bytes);
  }
}

TEST_CASE("the standard alphabet: + and / for 62 and 63", "[base64]") {
  CHECK(base64_encode("\xfb\xff\xbf") == "+/+/");
  CHECK(base64_encode(std::string("\0\0\0", 3)) == "AAAA");
  CHECK(base64_decode("+/+/") == std::string("\xfb\xff\xbf"));
}

TEST_CASE("binary bytes 0..255 round trip, at every length", "[base64]") {
  std::string all;
  for (int b = 0; b < 256; ++b) all += static_cast<char>(b);
  const std::string text = base64_encode(all);
  CHECK(text.size() == (256 + 2) / 3 * 4);
  CHECK(text.rfind("AAECAwQFBgcICQoL", 0) == 0);  // 00 01 02 ... 0b
  CHECK(base64_decode(text) == all);
  for (std::size_t n = 0; n <= all.size(); ++n) {
    const std::string part = all.substr(256 - n);  // ends in 0xff: high bits in the last group
    const std::string t = base64_encode(part);
    CHECK(t.size() % 4 == 0);
    CHECK(base64_decode(t) == part);
  }
}

TEST_CASE("invalid characters, padding and lengths are refused", "[base64]") {
  // clang-format off
  const std::vector<std::string> bad_texts{
      "Z", "Zg", "Zg=", "Zm9vY", "Zg===",                        // length not a multiple of 4
      "Zm9v!A==", "Zm 9v", "Zm9v\n", "Zm9v\r\nZm", "Zm-_",       // outside the alphabet
      "Zm9v\x80" "AAA", std::string("Zg\0=", 4),                 // (a high byte, a NUL)
      "=Zg=", "Z=g=", "Zg==Zg==", "Z===", "====", "Zm=v",        // "=" out of place
      "Zh==", "Zm9=", "AB==", "AAB="};                           // non-zero padding bits
  // clang-format on
  for (const std::string& bad : bad_texts) {
    INFO(bad);
    CHECK_FALSE(base64_decode(bad));
  }
  CHECK(base64_decode("") == std::string());
  CHECK(base64_decode("AA==") == std::string(1, '\0'));
  CHECK(base64_decode("AAA=") == std::string(2, '\0'));
}
