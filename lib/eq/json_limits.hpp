#pragma once
// The limits on every JSON text eq-tools reads, in one place.
//
// Records, record streams, score streams, action schemas, actions printed by a policy, model
// and pre-processing files all come from anyone's recordings. nlohmann-json parses without
// recursion, but writing a document out again (dump) and walking it recurse once per level, so
// a line of a million '[' would end the process on a stack overflow long after it was read.
// Every JSON text is therefore checked before it is parsed:
//   depth  at most kMaxJsonDepth nested arrays and objects (64; a transform record needs 3,
//          an action schema 4);
//   size   at most kMaxJsonBytes bytes in one document (64 MiB; a record is about 1 KiB).
// Reading is bounded too: read_json_text() stops at the size limit instead of reading a huge
// input into memory first, and JSON Lines are read by io::LineReader (io/line_reader.hpp), which
// refuses a line at the limit before it holds the rest. parse_json_document() is the one parser
// of a JSON text: the limits, then nlohmann's parse. Every refusal is an eq::Error naming the
// source:
//   "'x.json' line 3 nests arrays and objects deeper than 64 levels (at byte 65)"
//   "'x.json' is longer than the limit of 67108864 bytes of JSON"
//   "'x.json' is not valid JSON: parse error at line 1, column 3: ..."

#include <cstddef>
#include <istream>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace eq {

inline constexpr std::size_t kMaxJsonDepth = 64;
inline constexpr std::size_t kMaxJsonBytes = std::size_t(64) << 20;

struct JsonLimits {
  std::size_t max_depth = kMaxJsonDepth;
  std::size_t max_bytes = kMaxJsonBytes;
};

// Throws eq::Error naming `source` when `text` is longer than limits.max_bytes or nests arrays
// and objects deeper than limits.max_depth (brackets inside strings do not count). Says
// nothing about whether the text is valid JSON: the parser does that.
void check_json_limits(std::string_view text, const std::string& source,
                       const JsonLimits& limits = {});

// Reads `in` to its end, at most limits.max_bytes bytes; throws eq::Error naming `source` when
// there is more, or when reading fails.
std::string read_json_text(std::istream& in, const std::string& source,
                           const JsonLimits& limits = {});

// check_json_limits(), then one JSON document parsed from `text`, as nlohmann::json or (keys
// in the order written) nlohmann::ordered_json. Throws eq::Error "SOURCE is not valid JSON:
// parse error at ..." (or "number overflow parsing '1e999'") naming `source`.
nlohmann::json parse_json_document(std::string_view text, const std::string& source);
nlohmann::ordered_json parse_ordered_json_document(std::string_view text,
                                                   const std::string& source);

}  // namespace eq
