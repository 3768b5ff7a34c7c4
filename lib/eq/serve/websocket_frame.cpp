#include "eq/serve/websocket_frame.hpp"

#include <openssl/rand.h>
#include <openssl/sha.h>

#include <cstring>

#include "eq/serve/base64.hpp"

namespace eq::serve::ws {
namespace {

std::uint8_t byte_at(std::string_view bytes, std::size_t i) {
  return static_cast<std::uint8_t>(bytes[i]);
}

bool valid_opcode(std::uint8_t op) {
  return op <= 0x2 || (op >= 0x8 && op <= 0xa);
}

// The longest prefix of `text` of at most `limit` bytes that ends on a character boundary.
std::string_view utf8_prefix(std::string_view text, std::size_t limit) {
  if (text.size() <= limit) {
    return text;
  }
  std::size_t end = limit;
  while (end > 0 && (static_cast<std::uint8_t>(text[end]) & 0xc0) == 0x80) {
    --end;
  }
  return text.substr(0, end);
}

void random_bytes(unsigned char* out, int n) {
  if (RAND_bytes(out, n) != 1) {
    throw std::runtime_error("the system's random number generator failed");
  }
}

}  // namespace

std::optional<FrameHeader> parse_frame_header(std::string_view bytes, bool masked) {
  if (bytes.size() < 2) {
    return std::nullopt;
  }
  const std::uint8_t b0 = byte_at(bytes, 0);
  const std::uint8_t b1 = byte_at(bytes, 1);
  FrameHeader h;
  h.fin = (b0 & 0x80) != 0;
  if ((b0 & 0x70) != 0) {
    throw FrameError(close_code::protocol_error, "a frame with reserved bits set");
  }
  const std::uint8_t op = b0 & 0x0f;
  if (!valid_opcode(op)) {
    throw FrameError(close_code::protocol_error, "a frame of unknown opcode " + std::to_string(op));
  }
  h.opcode = static_cast<Opcode>(op);
  h.masked = (b1 & 0x80) != 0;
  if (h.masked != masked) {
    throw FrameError(close_code::protocol_error,
                     masked ? "an unmasked frame from a client" : "a masked frame from a server");
  }
  std::size_t at = 2;
  std::uint64_t length = b1 & 0x7f;
  if (length == 126) {
    if (bytes.size() < at + 2) {
      return std::nullopt;
    }
    length = (std::uint64_t{byte_at(bytes, 2)} << 8) | byte_at(bytes, 3);
    at += 2;
  } else if (length == 127) {
    if (bytes.size() < at + 8) {
      return std::nullopt;
    }
    length = 0;
    for (std::size_t i = 0; i < 8; ++i) {
      length = (length << 8) | byte_at(bytes, 2 + i);
    }
    if ((length >> 63) != 0) {
      throw FrameError(close_code::protocol_error, "a frame length with its top bit set");
    }
    at += 8;
  }
  h.length = length;
  if (h.is_control() && (!h.fin || length > 125)) {
    throw FrameError(close_code::protocol_error,
                     "a control frame that is fragmented or longer than 125 bytes");
  }
  if (h.masked) {
    if (bytes.size() < at + 4) {
      return std::nullopt;
    }
    for (std::size_t i = 0; i < 4; ++i) {
      h.mask[i] = byte_at(bytes, at + i);
    }
    at += 4;
  }
  h.size = at;
  return h;
}

std::string frame_header(Opcode opcode, bool fin, std::uint64_t length,
                         const std::array<std::uint8_t, 4>* mask) {
  std::string out;
  out.reserve(14);
  out.push_back(static_cast<char>((fin ? 0x80 : 0x00) | static_cast<std::uint8_t>(opcode)));
  const std::uint8_t mask_bit = mask ? 0x80 : 0x00;
  if (length < 126) {
    out.push_back(static_cast<char>(mask_bit | length));
  } else if (length <= 0xffff) {
    out.push_back(static_cast<char>(mask_bit | 126));
    out.push_back(static_cast<char>((length >> 8) & 0xff));
    out.push_back(static_cast<char>(length & 0xff));
  } else {
    out.push_back(static_cast<char>(mask_bit | 127));
    for (int shift = 56; shift >= 0; shift -= 8) {
      out.push_back(static_cast<char>((length >> shift) & 0xff));
    }
  }
  if (mask) {
    for (const std::uint8_t b : *mask) {
      out.push_back(static_cast<char>(b));
    }
  }
  return out;
}

void mask_payload(char* data, std::size_t n, const std::array<std::uint8_t, 4>& mask,
                  std::uint64_t offset) {
  // Byte by byte up to a key boundary, then four bytes at a time with the key as one word.
  std::size_t i = 0;
  while (i < n && ((offset + i) & 3) != 0) {
    data[i] = static_cast<char>(static_cast<std::uint8_t>(data[i]) ^ mask[(offset + i) & 3]);
    ++i;
  }
  std::uint32_t word = 0;
  std::memcpy(&word, mask.data(), 4);
  for (; i + 4 <= n; i += 4) {
    std::uint32_t chunk = 0;
    std::memcpy(&chunk, data + i, 4);
    chunk ^= word;
    std::memcpy(data + i, &chunk, 4);
  }
  for (; i < n; ++i) {
    data[i] = static_cast<char>(static_cast<std::uint8_t>(data[i]) ^ mask[(offset + i) & 3]);
  }
}

std::string close_payload(std::uint16_t code, std::string_view reason) {
  std::string out;
  out.push_back(static_cast<char>(code >> 8));
  out.push_back(static_cast<char>(code & 0xff));
  out += utf8_prefix(reason, 123);
  return out;
}

Close parse_close_payload(std::string_view payload) {
  Close close;
  if (payload.empty()) {
    return close;
  }
  if (payload.size() == 1) {
    throw FrameError(close_code::protocol_error, "a close frame of one byte");
  }
  close.code = static_cast<std::uint16_t>((byte_at(payload, 0) << 8) | byte_at(payload, 1));
  const std::uint16_t c = close.code;
  if (c < 1000 || (c >= 1004 && c <= 1006) || (c >= 1015 && c < 3000) || c >= 5000) {
    throw FrameError(close_code::protocol_error, "a close frame with the code " +
                                                     std::to_string(c) + ", which may not be sent");
  }
  close.reason = std::string(payload.substr(2));
  if (!is_utf8(close.reason)) {
    throw FrameError(close_code::invalid_data, "a close reason that is not UTF-8");
  }
  return close;
}

std::string accept_key(std::string_view client_key) {
  const std::string text = std::string(client_key) + "258EAFA5-E914-47DA-95CA-C5AB0DC85B11";
  unsigned char digest[SHA_DIGEST_LENGTH];
  SHA1(reinterpret_cast<const unsigned char*>(text.data()), text.size(), digest);
  return encode_base64(std::string_view(reinterpret_cast<const char*>(digest), sizeof digest));
}

std::string make_client_key() {
  unsigned char bytes[16];
  random_bytes(bytes, sizeof bytes);
  return encode_base64(std::string_view(reinterpret_cast<const char*>(bytes), sizeof bytes));
}

std::array<std::uint8_t, 4> make_mask() {
  std::array<std::uint8_t, 4> mask{};
  random_bytes(mask.data(), 4);
  return mask;
}

bool is_utf8(std::string_view text) {
  std::size_t i = 0;
  const std::size_t n = text.size();
  while (i < n) {
    const std::uint8_t c = byte_at(text, i);
    if (c < 0x80) {
      ++i;
      continue;
    }
    std::size_t extra = 0;
    std::uint32_t code = 0;
    if ((c & 0xe0) == 0xc0) {
      extra = 1;
      code = c & 0x1f;
    } else if ((c & 0xf0) == 0xe0) {
      extra = 2;
      code = c & 0x0f;
    } else if ((c & 0xf8) == 0xf0) {
      extra = 3;
      code = c & 0x07;
    } else {
      return false;
    }
    if (extra > n - 1 - i) {
      return false;  // the text ends inside the character
    }
    for (std::size_t k = 1; k <= extra; ++k) {
      const std::uint8_t cc = byte_at(text, i + k);
      if ((cc & 0xc0) != 0x80) {
        return false;
      }
      code = (code << 6) | (cc & 0x3f);
    }
    // Overlong forms, surrogates and code points past U+10FFFF are not UTF-8.
    if ((extra == 1 && code < 0x80) || (extra == 2 && code < 0x800) ||
        (extra == 3 && code < 0x10000) || code > 0x10ffff || (code >= 0xd800 && code <= 0xdfff)) {
      return false;
    }
    i += extra + 1;
  }
  return true;
}

}  // namespace eq::serve::ws
