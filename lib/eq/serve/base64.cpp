#include "eq/serve/base64.hpp"

#include <openssl/evp.h>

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

}  // namespace eq::serve
