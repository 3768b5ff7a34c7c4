#pragma once
// Base64 (RFC 4648, standard alphabet, with '=' padding, no line breaks), by OpenSSL's
// EVP_EncodeBlock and EVP_DecodeBlock.
//
// decode_base64 refuses (eq::Error naming `where`) text whose length is not a multiple of 4 or
// that holds a character outside the alphabet (EVP_DecodeBlock's check), and text that would
// decode to more than `limit` bytes, before allocating.

#include <cstddef>
#include <string>
#include <string_view>

namespace eq::serve {

std::string encode_base64(std::string_view bytes);
std::string decode_base64(std::string_view text, std::size_t limit, const std::string& where);
// The bytes Python's base64.b64decode(text) gives (validate=False, what json-numpy calls):
// characters outside the alphabet are skipped, a padding that completes a group of four ends
// the data, and a last group of one character ("number of data characters ... cannot be 1 more
// than a multiple of 4") or of two or three without padding ("Incorrect padding") is an
// error, as is a character that is not ASCII; throws eq::Error naming `where` for those and
// for data over `limit` bytes.
std::string decode_base64_python(std::string_view text, std::size_t limit,
                                 const std::string& where);
// The number of bytes `text` decodes to (length and padding only, no validation).
std::size_t decoded_base64_size(std::string_view text);

}  // namespace eq::serve
