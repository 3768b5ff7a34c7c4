#pragma once
// The bodies of the libFuzzer targets, one function per target: fuzz_TARGET(data, size) feeds
// one input to the library the way the tools do and returns 0 (or -1: an input the target
// does not take, not to be added to the corpus). tests/fuzz/fuzz_TARGET.cpp calls it from
// LLVMFuzzerTestOneInput; the unit test hostile_regress_test.cpp calls it on every input of
// tests/fixtures/regress/TARGET, so findings stay fixed in a plain `make check` too.
// Only eq::Error may leave the library; a broken invariant aborts (fuzz_support.hpp).

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "eq/action/json.hpp"
#include "eq/action/schema.hpp"
#include "eq/error.hpp"
#include "eq/io/codec.hpp"
#include "eq/io/frame_reader.hpp"
#include "eq/io/frame_writer.hpp"
#include "eq/jsonl.hpp"
#include "eq/record.hpp"
#include "eq/transform.hpp"
#include "fuzz_support.hpp"

namespace eq::fuzz {

// Fuzzes the frame-stream reader (eq/io/frame_reader.hpp) as every tool reads its input: a
// stream of concatenated PNG, PNM, PAM and PFM frames (or one JPEG), frame by frame to the end.
// Invariants checked: every frame is a non-empty image of a supported type within the pixel
// limit, and frames_read() counts the frames returned.
inline int fuzz_frame_reader(const std::uint8_t* data, std::size_t size) {
  // Other formats go to OpenCV's imgcodecs through a plug-in: not our code, not fuzzed here.
  if (size >= 3 && eq::io::sniff_format(eq::io::ByteSpan(data, size)) == eq::io::Format::other) {
    return -1;
  }
  const MemoryFile file(data, size);
  const eq::io::Limits limits = small_limits();
  try {
    eq::io::FrameReader reader(file.path(), limits);
    int frames = 0;
    while (auto frame = reader.next()) {
      ++frames;
      const cv::Mat& image = frame->image;
      if (image.empty() || std::uint64_t(image.total()) > limits.max_pixels) {
        broken("a frame is empty or beyond the pixel limit");
      }
      eq::io::check_frame_type(image, "the frame");
      if (reader.frames_read() != frames) {
        broken("frames_read() does not count the frames");
      }
    }
    if (!reader.at_end()) {
      broken("next() ended the stream but at_end() is false");
    }
  } catch (const eq::Error&) {
  }
  return 0;
}

// Fuzzes the image decoders as the tools call them on a file argument (eq::io::decode_image:
// PNG, JPEG, PNM, PAM, PFM from memory). A decoded image is re-encoded in the format it came
// in (when that format can hold it) and decoded again: lossless formats must give the same
// pixels back, which checks the decoders against the encoders on inputs nobody wrote.
inline int fuzz_decode_image(const std::uint8_t* data, std::size_t size) {
  const eq::io::ByteSpan bytes(data, size);
  if (size >= 3 && eq::io::sniff_format(bytes) == eq::io::Format::other) {
    return -1;  // imgcodecs' formats: not our code
  }
  const eq::io::Limits limits = small_limits();
  eq::io::Frame frame;
  try {
    frame = eq::io::decode_image(bytes, limits, "the input");
  } catch (const eq::Error&) {
    return 0;
  }
  if (frame.image.empty() || std::uint64_t(frame.image.total()) > limits.max_pixels) {
    broken("a decoded image is empty or beyond the pixel limit");
  }
  const eq::io::Format format = frame.format;
  if (format == eq::io::Format::jpeg || !eq::io::can_hold(format, frame.image)) {
    return 0;
  }
  const std::string encoded = eq::io::encode(frame.image, {format});
  const eq::io::Frame again = eq::io::decode_image(
      eq::io::ByteSpan(reinterpret_cast<const unsigned char*>(encoded.data()), encoded.size()),
      limits, "the re-encoded image");
  if (again.image.size() != frame.image.size() || again.image.type() != frame.image.type() ||
      cv::norm(again.image, frame.image, cv::NORM_INF) != 0.0) {
    // NaN samples of a PFM compare unequal to themselves; only a real difference counts.
    if (format != eq::io::Format::pfm || cv::checkRange(frame.image)) {
      broken("re-encoding a decoded image and decoding it changed its pixels");
    }
  }
  return 0;
}

// Fuzzes the transform record parser (eq/record.hpp) as eq-uncanon reads -t FILE: the text is
// parsed as one JSON document under the JSON limits, then validated as a record. A record that
// is accepted must survive the round trip to_json -> record_from_json unchanged.
inline int fuzz_record(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  eq::TransformRecord record;
  try {
    record = eq::record_from_json(eq::parse_json(text, "the record"));
  } catch (const eq::Error&) {
    return 0;
  }
  const nlohmann::json written = eq::to_json(record);
  const eq::TransformRecord again = eq::record_from_json(written);
  if (eq::to_json(again) != written) {
    broken("a record read back from its own JSON differs");
  }
  return 0;
}

// "a\tb" -> {"a", "b"}.
inline std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> items;
  std::size_t begin = 0;
  for (;;) {
    const auto end = text.find(separator, begin);
    items.push_back(text.substr(begin, end - begin));
    if (end == std::string::npos) {
      return items;
    }
    begin = end + 1;
  }
}

// Fuzzes the action layer as eq-uncanon uses it: an action schema (-s, schema.hpp) or a list
// of field shorthands (-f, shorthand.hpp), and an action mapped through it.
//
// Input layout: the first byte picks the mode; the rest is split at the first newline into a
// schema part and an action part (one JSON document).
//   mode even: the schema part is a schema document
//   mode odd:  the schema part is shorthands, one per tab-separated item
// An accepted schema must write itself out (to_json) as a schema that reads back the same; an
// action it maps under the identity must compare to itself at distance 0 field by field.
inline int fuzz_action_schema(const std::uint8_t* data, std::size_t size) {
  using eq::action::Json;
  using eq::action::Schema;
  if (size < 1) {
    return -1;
  }
  const bool shorthands = (data[0] & 1) != 0;
  const std::string rest(reinterpret_cast<const char*>(data + 1), size - 1);
  const auto newline = rest.find('\n');
  const std::string schema_text = rest.substr(0, newline);
  const std::string action_text = newline == std::string::npos ? "" : rest.substr(newline + 1);
  Schema schema;
  try {
    schema = shorthands ? Schema::from_shorthands(split(schema_text, '\t'))
                        : Schema::from_json(eq::action::parse_document(schema_text, "the schema"));
  } catch (const eq::Error&) {
    return 0;
  }
  const Json written = schema.to_json();
  if (Schema::from_json(written).to_json() != written) {
    broken("a schema read back from its own JSON differs");
  }
  try {
    const Json action = eq::action::parse_document(action_text, "the action");
    const Json mapped = schema.apply(action, eq::Affine2());
    for (const auto& distance : schema.compare(mapped, mapped)) {
      if (!(distance.distance == 0.0)) {
        broken("an action is not at distance 0 from itself");
      }
    }
    (void)eq::action::dump_line(mapped);
  } catch (const eq::Error&) {
  }
  return 0;
}

// Fuzzes the JSON Lines reader (eq/jsonl.hpp) as the tools read record and score streams:
// every document to the end, under the JSON limits, then written back as one line.
inline int fuzz_json_lines(const std::uint8_t* data, std::size_t size) {
  const MemoryFile file(data, size);
  static std::FILE* const sink = std::fopen("/dev/null", "w");
  try {
    eq::JsonLinesReader reader(file.path());
    long previous = 0;
    while (auto document = reader.next()) {
      if (reader.line() <= previous) {
        broken("line numbers do not increase");
      }
      previous = reader.line();
      eq::write_json_line(*document, sink);
    }
  } catch (const eq::Error&) {
  }
  return 0;
}

}  // namespace eq::fuzz
