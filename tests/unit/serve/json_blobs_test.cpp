// eq-serve's fast path for JSON with long base64 strings (lib/eq/serve/json_blobs.hpp): the
// oracle is nlohmann's own parse and dump, which it must match on every text, valid or not.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "eq/serve/json_blobs.hpp"

namespace {

using OJson = nlohmann::ordered_json;

std::string blob_of(char c, std::size_t n = eq::serve::kJsonBlobMin) {
  return std::string(n, c);
}

std::vector<std::string> json_blobs_texts() {
  const std::string a = blob_of('A', 300) + "+/==";
  const std::string b = blob_of('z', eq::serve::kJsonBlobMin);
  const std::string short_one = blob_of('Q', eq::serve::kJsonBlobMin - 1);
  return {
      // json-numpy requests: one image, two, nested, in arrays
      R"({"image": {"__numpy__": ")" + a + R"(", "dtype": "|u1", "shape": [2, 2, 3]},
          "instruction": "pick up the cup"})",
      R"({"full_image":{"__numpy__":")" + a + R"(","dtype":"|u1","shape":[1]},"wrist_image":)" +
          R"({"__numpy__":")" + b + R"(","dtype":"|u1","shape":[1]},"state":[0.5,-1e-3],)" +
          R"("instruction":"x"})",
      "[\"" + a + "\", 1, \"" + short_one + "\", [\"" + b + "\"], {\"k\": \"" + a + "\"}]",
      "\"" + a + "\"",
      // a long base64 key, with and without white space before the colon
      "{\"" + a + "\": \"" + b + "\", \"" + b + "\" \n : 3}",
      // duplicate keys: the last value wins, at the first key's place
      R"({"x": 1, "y": ")" + a + R"(", "x": ")" + b + R"("})",
      R"({"x": ")" + a + R"(", "x": ")" + b + R"(", "x": ")" + a + R"("})",
      // escapes and non-base64 characters: parsed the ordinary way
      R"({"s": "a\"b\\c)" + a + R"(", "t": "\u00e9)" + b + R"(", "u": ")" + a + R"(-"})",
      R"({"encoded": "{\"image\": \")" + a + R"(\"}"})",
      // invalid texts: each must stay invalid
      R"({"image": ")" + a + R"(",})",
      R"({"image": ")" + a + R"(" "b": 1})",
      R"({"image": ")" + a + R"(")",
      R"({"image": ")" + a,
      R"({"image": ")" + a + R"("} trailing)",
      R"({")" + a + R"(" ")" + b + R"("})",
      R"([")" + a + R"(", ])",
      "",
      "{\"a\": \"" + a + "\x01\"}",
  };
}

TEST(JsonBlobs, ParsesAsNlohmannDoes) {
  for (const auto& text : json_blobs_texts()) {
    const OJson expected = OJson::parse(text, nullptr, false);
    const OJson got = eq::serve::parse_json_blobs(text);
    EXPECT_EQ(got.is_discarded(), expected.is_discarded()) << text.substr(0, 120);
    if (!expected.is_discarded()) {
      EXPECT_EQ(got, expected) << text.substr(0, 120);
      EXPECT_EQ(got.dump(), expected.dump()) << text.substr(0, 120);  // member order too
    }
  }
}

TEST(JsonBlobs, DumpsAsNlohmannDoes) {
  for (const auto& text : json_blobs_texts()) {
    const OJson value = OJson::parse(text, nullptr, false);
    if (!value.is_discarded()) {
      EXPECT_EQ(eq::serve::dump_json_blobs(value), value.dump()) << text.substr(0, 120);
    }
  }
  const OJson numbers = OJson::parse(R"({"f": [0.1, 1e300, -0.0, 3], "n": null, "b": [true, false],
                                        "e": {}, "l": [], "u": "\u00e9\n"})");
  EXPECT_EQ(eq::serve::dump_json_blobs(numbers), numbers.dump());
}

}  // namespace
