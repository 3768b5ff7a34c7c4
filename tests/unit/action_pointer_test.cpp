#include "eq/action/pointer.hpp"

#include <gtest/gtest.h>

#include "test_support.hpp"

#include <functional>

#include "eq/error.hpp"

namespace eq::action {
namespace {

using eq::test::error_of;

std::vector<std::string> texts(const std::vector<Pointer>& pointers) {
  std::vector<std::string> out;
  for (const auto& p : pointers) {
    out.push_back(p.to_string());
  }
  return out;
}

TEST(ActionPointer, ParsesTokensAndEscapes) {
  const Pointer p = Pointer::parse("/a~1b/m~0n/*/0");
  ASSERT_EQ(p.tokens().size(), 4u);
  EXPECT_EQ(p.tokens()[0].text, "a/b");
  EXPECT_EQ(p.tokens()[1].text, "m~n");
  EXPECT_TRUE(p.tokens()[2].wildcard);
  EXPECT_FALSE(p.tokens()[3].wildcard);
  EXPECT_TRUE(p.has_wildcard());
  EXPECT_EQ(p.to_string(), "/a~1b/m~0n/*/0");
  // "~01" is "~1" unescaped once, not "/".
  EXPECT_EQ(Pointer::parse("/~01").tokens()[0].text, "~1");
  EXPECT_TRUE(Pointer::parse("").tokens().empty());
  EXPECT_EQ(Pointer::parse("/").tokens()[0].text, "");
  EXPECT_EQ(Pointer::parse("//x").tokens().size(), 2u);
}

TEST(ActionPointer, RejectsBadText) {
  EXPECT_EQ(error_of([] { Pointer::parse("pick"); }),
            "the pointer 'pick' must start with '/' (did you mean '/pick'?)");
  EXPECT_NE(error_of([] { Pointer::parse("/a~2"); }).find("'/a~2' has a '~' not followed"),
            std::string::npos);
  EXPECT_THROW(Pointer::parse("/a~"), Error);
}

TEST(ActionPointer, GetsValuesOfRfc6901Examples) {
  // The example document of RFC 6901 section 5.
  const Json doc = Json::parse(R"({"foo": ["bar", "baz"], "": 0, "a/b": 1, "c%d": 2, "e^f": 3,
      "g|h": 4, "i\\j": 5, "k\"l": 6, " ": 7, "m~n": 8})");
  EXPECT_EQ(Pointer::parse("").get(doc), doc);
  EXPECT_EQ(Pointer::parse("/foo/0").get(doc), "bar");
  EXPECT_EQ(Pointer::parse("/").get(doc), 0);
  EXPECT_EQ(Pointer::parse("/a~1b").get(doc), 1);
  EXPECT_EQ(Pointer::parse("/c%d").get(doc), 2);
  EXPECT_EQ(Pointer::parse("/i\\j").get(doc), 5);
  EXPECT_EQ(Pointer::parse("/ ").get(doc), 7);
  EXPECT_EQ(Pointer::parse("/m~0n").get(doc), 8);
}

TEST(ActionPointer, ExpandsWildcardsOverArraysAndObjects) {
  const Json doc = Json::parse(
      R"({"steps": [{"xy": [1, 2]}, {"xy": [3, 4]}, {"xy": [5, 6]}],
          "arms": {"right": {"xy": [0, 0]}, "left": {"xy": [1, 1]}}, "none": []})");
  EXPECT_EQ(texts(Pointer::parse("/steps/*/xy").expand(doc)),
            (std::vector<std::string>{"/steps/0/xy", "/steps/1/xy", "/steps/2/xy"}));
  // Objects in document order (ordered_json keeps it).
  EXPECT_EQ(texts(Pointer::parse("/arms/*/xy").expand(doc)),
            (std::vector<std::string>{"/arms/right/xy", "/arms/left/xy"}));
  EXPECT_EQ(texts(Pointer::parse("/steps/*/xy/*").expand(doc)).size(), 6u);
  EXPECT_TRUE(Pointer::parse("/none/*").expand(doc).empty());
  EXPECT_EQ(texts(Pointer::parse("/steps/1/xy").expand(doc)),
            (std::vector<std::string>{"/steps/1/xy"}));
}

TEST(ActionPointer, EscapesKeysFoundByAWildcard) {
  const Json doc = Json::parse(R"({"a/b": 1, "c~d": 2})");
  const auto found = Pointer::parse("/*").expand(doc);
  EXPECT_EQ(texts(found), (std::vector<std::string>{"/a~1b", "/c~0d"}));
  EXPECT_EQ(found[1].get(doc), 2);
  EXPECT_EQ(Pointer::parse(found[0].to_string()), found[0]);
}

TEST(ActionPointer, NamesWhatIsMissing) {
  const Json doc = Json::parse(R"({"pick": [1, 2], "steps": [{"xy": [1, 2]}, {}], "n": 5})");
  EXPECT_EQ(error_of([&] { Pointer::parse("/place").expand(doc); }), "the action has no /place");
  EXPECT_EQ(error_of([&] { Pointer::parse("/steps/*/xy").expand(doc); }),
            "the action has no /steps/1/xy");
  EXPECT_EQ(error_of([&] { Pointer::parse("/steps/5/xy").expand(doc); }),
            "the action has no /steps/5/xy (/steps is an array of 2 elements)");
  EXPECT_EQ(error_of([&] { Pointer::parse("/pick/01").get(doc); }),
            "the action has no /pick/01 (/pick is an array of 2 elements)");
  EXPECT_EQ(error_of([&] { Pointer::parse("/pick/-").get(doc); }),
            "the action has no /pick/- (/pick is an array of 2 elements)");
  EXPECT_EQ(error_of([&] { Pointer::parse("/n/*").expand(doc, "the second action"); }),
            "the second action has no /n/* (/n is 5)");
  EXPECT_EQ(error_of([&] { Pointer::parse("/x").expand(Json::array({1})); }),
            "the action has no /x (it is an array of 1 element)");
}

TEST(ActionPointer, GetsMutableValues) {
  Json doc = Json::parse(R"({"a": [10, 20]})");
  Pointer::parse("/a/1").get(doc) = 7;
  EXPECT_EQ(doc, Json::parse(R"({"a": [10, 7]})"));
  EXPECT_THROW(Pointer::parse("/a/*").get(doc), Error);
}

}  // namespace
}  // namespace eq::action
