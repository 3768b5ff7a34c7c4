#pragma once
// JSON texts that carry long base64 strings (json-numpy images: 200 kB for a 224x224 RGB image),
// parsed and written without nlohmann's per-character lexer and escaper on those strings, which
// cost about 10 ns a byte each way (most of the proxy's time per step, measured with perf).
//
// parse_json_blobs(text): the same document as nlohmann::ordered_json::parse(text) (nullptr
// callback, no exceptions: discarded when the text is not valid JSON), made thus: one scan of
// the text finds its string tokens; each string value (not an object key) of at least
// kJsonBlobMin characters, all of the base64 alphabet [A-Za-z0-9+/=], is held aside and left
// empty in a copy of the text that nlohmann parses; a parser callback puts each held string
// back in place as its (n-th) string value is parsed, so duplicate keys resolve as nlohmann's
// own parse resolves them. Removing base64 characters from inside a string token cannot make an
// invalid text valid, nor a valid one invalid.
//
// dump_json_blobs(value): the same text as value.dump() (compact), with every string of the
// base64 alphabet written as it is (such a string needs no escapes) instead of through the
// escaper.

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace eq::serve {

inline constexpr std::size_t kJsonBlobMin = 256;

nlohmann::ordered_json parse_json_blobs(std::string_view text);
std::string dump_json_blobs(const nlohmann::ordered_json& value);

}  // namespace eq::serve
