// Hostile JSON: the limits of json_limits.hpp on every parser, and regressions of the crashes
// they fix (a deeply nested document was parsed, then a stack overflow ended the process when
// it was written out or shown in a message: eq-uncanon, eq-canon --scores, eq-check policy).

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "eq/action/json.hpp"
#include "eq/action/schema.hpp"
#include "eq/process/subprocess.hpp"
#include "eq/error.hpp"
#include "eq/json_limits.hpp"
#include "eq/jsonl.hpp"
#include "eq/record.hpp"
#include "io_support.hpp"
#include "test_support.hpp"

namespace eq {
namespace {

using test::error_of;

std::string nested(std::size_t depth, const std::string& inside = "") {
  return std::string(depth, '[') + inside + std::string(depth, ']');
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(HostileJson, DepthUpToTheLimitIsAccepted) {
  EXPECT_EQ(error_of([] { check_json_limits(nested(64), "x"); }), "(no error)");
  EXPECT_EQ(error_of([] { check_json_limits("{\"a\":" + nested(63) + "}", "x"); }), "(no error)");
  EXPECT_EQ(parse_json(nested(64), "x").size(), 1u);
}

TEST(HostileJson, OneLevelTooDeepIsRefusedNamingTheSourceAndByte) {
  EXPECT_EQ(error_of([] { check_json_limits(" " + nested(65), "'a.json' line 3"); }),
            "'a.json' line 3 nests arrays and objects deeper than 64 levels (at byte 66)");
  EXPECT_EQ(error_of([] {
              check_json_limits("{\"a\":[{\"b\":[[1]]}]}", "s", {3, 100});
            }),
            "s nests arrays and objects deeper than 3 levels (at byte 12)");
}

TEST(HostileJson, BracketsInsideStringsDoNotCount) {
  const std::string text = "[\"" + std::string(1000, '[') + "\\\"" + std::string(1000, '{') + "\"]";
  EXPECT_EQ(error_of([&] { check_json_limits(text, "x"); }), "(no error)");
  EXPECT_EQ(parse_json(text, "x")[0].get<std::string>().size(), 2001u);
  // An escaped backslash before the closing quote ends the string: what follows counts.
  EXPECT_TRUE(contains(error_of([] { check_json_limits("[\"\\\\\"," + nested(64) + "]", "x"); }),
                       "deeper than 64 levels"));
}

TEST(HostileJson, SizeLimit) {
  EXPECT_EQ(error_of([] {
              check_json_limits(std::string(11, ' '), "x", {64, 10});
            }),
            "x is longer than the limit of 10 bytes of JSON");
  EXPECT_EQ(error_of([] { check_json_limits(std::string(10, ' '), "x", {64, 10}); }), "(no error)");
}

// Regression: each of these parsed, then crashed the tool on a stack overflow.
TEST(HostileJson, EveryParserRefusesDeepDocuments) {
  const std::string deep = nested(100000);
  EXPECT_TRUE(contains(error_of([&] { parse_json(deep, "the scores"); }), "deeper than 64"));
  EXPECT_TRUE(contains(error_of([&] {
                         action::parse_document("{\"pick\":[1,2],\"x\":" + deep + "}",
                                                "the action");
                       }),
                       "the action nests arrays and objects deeper than 64 levels"));
  EXPECT_TRUE(
      contains(error_of([&] { action::Schema::from_argument("{\"fields\":" + deep + "}"); }),
               "deeper than 64"));
  EXPECT_TRUE(contains(
      error_of([&] { action::Schema::from_shorthands({"/pick=pixel_point,x=" + nested(100)}); }),
      "deeper than 64"));
}

// Regression: 1e999 made nlohmann throw out_of_range, which reached the tools as an
// "internal error" instead of a message about the input.
TEST(HostileJson, NumberOverflowIsAnInputError) {
  EXPECT_EQ(error_of([] { parse_json("[1e999]", "'s.jsonl' line 1"); }),
            "'s.jsonl' line 1 is not valid JSON: number overflow parsing '1e999'");
  EXPECT_EQ(error_of([] { action::parse_document("{\"a\":-1e999}", "the action"); }),
            "the action is not valid JSON: number overflow parsing '-1e999'");
}

TEST(HostileJson, ReadJsonTextIsBounded) {
  std::istringstream small(std::string(100, 'x'));
  EXPECT_EQ(read_json_text(small, "x", {64, 100}).size(), 100u);
  std::istringstream big(std::string(101, 'x'));
  EXPECT_EQ(error_of([&] {
              read_json_text(big, "'r.json'", {64, 100});
            }),
            "'r.json' is longer than the limit of 100 bytes of JSON");
}

TEST(HostileJson, JsonLinesReaderNamesTheDeepLine) {
  const std::string path = iotest::temp_dir() + "/deep.jsonl";
  std::ofstream(path) << "[1,2]\n\n" << nested(100000) << "\n";
  JsonLinesReader reader(path);
  ASSERT_TRUE(reader.next());
  EXPECT_EQ(error_of([&] { reader.next(); }),
            "'" + path + "' line 3 nests arrays and objects deeper than 64 levels (at byte 65)");
}

TEST(HostileJson, RecordFileOfNestedExtrasIsRefused) {
  const std::string path = iotest::temp_dir() + "/deep-record.json";
  std::ofstream(path) << "{\"note\":" << nested(100) << "}";
  EXPECT_TRUE(contains(error_of([&] { read_record_file(path); }), "deeper than 64 levels"));
}

// A policy's stderr reaches eq-check's one-line message: control bytes are shown as '?'.
TEST(HostileJson, PolicyStderrControlBytesAreMadePrintable) {
  process::ProcessResult result;
  const char raw[] = "\n  \x1b]0;title\x07 oops\0x\x1b[31m red\t! \n next";
  result.error.assign(raw, sizeof raw - 1);
  EXPECT_EQ(result.first_error_line(), "?]0;title? oops?x?[31m red\t!");
}

}  // namespace
}  // namespace eq
