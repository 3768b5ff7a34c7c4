#include "eq/serve/json_blobs.hpp"

#include <array>
#include <cstring>
#include <vector>

namespace eq::serve {
namespace {

using OJson = nlohmann::ordered_json;

constexpr std::array<bool, 256> json_blobs_alphabet() {
  std::array<bool, 256> table{};
  for (int c = 'A'; c <= 'Z'; ++c)
    table[static_cast<std::size_t>(c)] = true;
  for (int c = 'a'; c <= 'z'; ++c)
    table[static_cast<std::size_t>(c)] = true;
  for (int c = '0'; c <= '9'; ++c)
    table[static_cast<std::size_t>(c)] = true;
  table['+'] = table['/'] = table['='] = true;
  return table;
}

constexpr std::array<bool, 256> kJsonBlobsBase64 = json_blobs_alphabet();

// A table lookup a byte (measured with perf: a third of the cost of a branch-free test of the
// ranges, which GCC did not vectorize).
bool json_blobs_is_base64(std::string_view s) {
  for (const char c : s) {
    if (!kJsonBlobsBase64[static_cast<unsigned char>(c)])
      return false;
  }
  return true;
}

// A held string: the ordinal of its string value in the text, and its characters.
struct JsonBlob {
  std::size_t ordinal;
  std::string_view text;
};

void json_blobs_write(const OJson& value, std::string& out) {
  switch (value.type()) {
    case OJson::value_t::object: {
      out += '{';
      bool first = true;
      for (const auto& [key, member] : value.items()) {
        if (!first)
          out += ',';
        first = false;
        out += OJson(key).dump();
        out += ':';
        json_blobs_write(member, out);
      }
      out += '}';
      return;
    }
    case OJson::value_t::array: {
      out += '[';
      for (std::size_t i = 0; i < value.size(); ++i) {
        if (i > 0)
          out += ',';
        json_blobs_write(value[i], out);
      }
      out += ']';
      return;
    }
    case OJson::value_t::string: {
      const auto& s = value.get_ref<const std::string&>();
      if (s.size() >= kJsonBlobMin && json_blobs_is_base64(s)) {
        out += '"';
        out += s;
        out += '"';
        return;
      }
      out += value.dump();
      return;
    }
    default:
      out += value.dump();
      return;
  }
}

}  // namespace

OJson parse_json_blobs(std::string_view text) {
  std::vector<JsonBlob> blobs;
  std::string skeleton;
  std::size_t copied = 0;  // text[0, copied) is in the skeleton
  std::size_t ordinal = 0;
  std::size_t at = 0;
  while (at < text.size()) {
    const void* quote = std::memchr(text.data() + at, '"', text.size() - at);
    if (!quote)
      break;
    const std::size_t open =
        static_cast<std::size_t>(static_cast<const char*>(quote) - text.data());
    std::size_t i = open + 1;
    bool plain = true;  // base64 characters only
    while (i < text.size()) {
      const auto c = static_cast<unsigned char>(text[i]);
      if (kJsonBlobsBase64[c]) {  // the common case, first
        ++i;
        continue;
      }
      if (c == '"')
        break;
      plain = false;
      i += c == '\\' ? 2 : 1;
    }
    if (i >= text.size())
      break;  // an unterminated string: nlohmann says so
    const std::size_t close = i;
    std::size_t next = close + 1;
    while (next < text.size() &&
           (text[next] == ' ' || text[next] == '\t' || text[next] == '\n' || text[next] == '\r'))
      ++next;
    const bool key = next < text.size() && text[next] == ':';
    if (!key) {
      if (plain && close - open - 1 >= kJsonBlobMin) {
        if (skeleton.empty())
          skeleton.reserve(text.size() / 8 + 256);
        skeleton.append(text.data() + copied, open + 1 - copied);
        copied = close;
        blobs.push_back({ordinal, text.substr(open + 1, close - open - 1)});
      }
      ++ordinal;
    }
    at = close + 1;
  }
  if (blobs.empty()) {
    return OJson::parse(text.begin(), text.end(), nullptr, false);
  }
  skeleton.append(text.data() + copied, text.size() - copied);
  std::size_t seen = 0;
  std::size_t next_blob = 0;
  const OJson::parser_callback_t put_back = [&](int, OJson::parse_event_t event, OJson& parsed) {
    if (event == OJson::parse_event_t::value && parsed.is_string()) {
      if (next_blob < blobs.size() && blobs[next_blob].ordinal == seen) {
        parsed = std::string(blobs[next_blob].text);
        ++next_blob;
      }
      ++seen;
    }
    return true;
  };
  return OJson::parse(skeleton, put_back, false);
}

std::string dump_json_blobs(const OJson& value) {
  std::string out;
  json_blobs_write(value, out);
  return out;
}

}  // namespace eq::serve
