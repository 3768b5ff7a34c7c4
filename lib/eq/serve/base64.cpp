#include "eq/serve/base64.hpp"

#include <openssl/evp.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>

#include "eq/error.hpp"

namespace eq::serve {

std::string encode_base64(std::string_view bytes) {
  if (bytes.size() > static_cast<std::size_t>(std::numeric_limits<int>::max() / 4 * 3)) {
    throw Error("cannot base64-encode " + std::to_string(bytes.size()) + " bytes at once");
  }
  std::string text(4 * ((bytes.size() + 2) / 3) + 1, '\0');
  const int n = EVP_EncodeBlock(reinterpret_cast<unsigned char*>(text.data()),
                                reinterpret_cast<const unsigned char*>(bytes.data()),
                                static_cast<int>(bytes.size()));
  text.resize(static_cast<std::size_t>(n));
  return text;
}

std::size_t decoded_base64_size(std::string_view text) {
  std::size_t size = text.size() / 4 * 3;
  if (!text.empty() && text.back() == '=') {
    --size;
    if (text.size() >= 2 && text[text.size() - 2] == '=') {
      --size;
    }
  }
  return size;
}

std::string decode_base64(std::string_view text, std::size_t limit, const std::string& where) {
  if (text.size() % 4 != 0) {
    throw Error(where + ": base64 text of " + std::to_string(text.size()) +
                " characters (not a multiple of 4)");
  }
  const std::size_t size = decoded_base64_size(text);
  if (size > limit) {
    throw Error(where + ": " + std::to_string(size) + " bytes of base64 data exceed the limit of " +
                std::to_string(limit));
  }
  if (text.size() > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    throw Error(where + ": base64 text too long");
  }
  std::string bytes(text.size() / 4 * 3, '\0');
  // EVP_DecodeBlock trims surrounding white space, which base64 in JSON never has: a length it
  // does not decode in full is trouble too.
  const int n = EVP_DecodeBlock(reinterpret_cast<unsigned char*>(bytes.data()),
                                reinterpret_cast<const unsigned char*>(text.data()),
                                static_cast<int>(text.size()));
  if (n < 0 || static_cast<std::size_t>(n) != bytes.size()) {
    throw Error(where + ": not valid base64");
  }
  bytes.resize(size);
  return bytes;
}

std::string decode_base64_python(std::string_view text, std::size_t limit,
                                 const std::string& where) {
  static const std::array<std::int8_t, 256> table = [] {
    std::array<std::int8_t, 256> t{};
    t.fill(-1);
    const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for (int i = 0; i < 64; ++i) {
      t[static_cast<unsigned char>(alphabet[i])] = static_cast<std::int8_t>(i);
    }
    return t;
  }();
  std::string out;
  out.reserve(std::min(limit, text.size() / 4 * 3 + 3));
  int quad = 0;  // position in the group of four
  int pads = 0;
  unsigned left = 0;
  std::size_t data_chars = 0;
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (c >= 0x80) {
      throw Error(where + ": base64 text with a character that is not ASCII");
    }
    if (c == '=') {
      if (quad >= 2 && quad + ++pads >= 4) {
        return out;  // a padding that completes the group ends the data
      }
      continue;
    }
    const int v = table[c];
    if (v < 0) {
      continue;
    }
    pads = 0;
    ++data_chars;
    const auto u = static_cast<unsigned>(v);
    switch (quad) {
      case 0:
        left = u;
        quad = 1;
        break;
      case 1:
        out.push_back(static_cast<char>((left << 2) | (u >> 4)));
        left = u & 0x0f;
        quad = 2;
        break;
      case 2:
        out.push_back(static_cast<char>((left << 4) | (u >> 2)));
        left = u & 0x03;
        quad = 3;
        break;
      default:
        out.push_back(static_cast<char>((left << 6) | u));
        quad = 0;
        break;
    }
    if (out.size() > limit) {
      throw Error(where + ": base64 data over the limit of " + std::to_string(limit) + " bytes");
    }
  }
  if (quad == 1) {
    throw Error(where + ": invalid base64: the number of data characters (" +
                std::to_string(data_chars) + ") cannot be 1 more than a multiple of 4");
  }
  if (quad != 0) {
    throw Error(where + ": invalid base64: incorrect padding");
  }
  return out;
}

}  // namespace eq::serve
