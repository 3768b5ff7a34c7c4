#pragma once
// The websocket wire format (RFC 6455): frame headers, masking, close payloads, the handshake's
// accept key and UTF-8 validation, for the websocket relay (websocket_relay.hpp), which speaks
// the protocol on both sides (the client's connection and the upstream's).
//
// A frame is a 2-byte header (FIN, three reserved bits, the opcode; the MASK bit and a 7-bit
// length), an extended length (16 bits when the 7-bit one is 126, 64 bits when 127), a 4-byte
// masking key when MASK is set, then the payload. Clients mask every frame, servers none;
// control frames (close, ping, pong) carry at most 125 bytes and are never fragmented.
//
// parse_frame_header reads a header from the start of a buffer before any payload byte is
// needed, so that a receiver can refuse a message too big by its declared length (close code
// 1009) without reading it; it throws FrameError with the close code a violation calls for
// (1002 protocol error: reserved bits without an extension, an unknown opcode, a fragmented or
// long control frame, a 64-bit length with its top bit set, a frame whose masking is wrong for
// its direction).

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace eq::serve::ws {

enum class Opcode : std::uint8_t {
  continuation = 0x0,
  text = 0x1,
  binary = 0x2,
  close = 0x8,
  ping = 0x9,
  pong = 0xa,
};

// Close codes (RFC 6455 section 7.4.1; 1013 from the IANA registry).
namespace close_code {
inline constexpr std::uint16_t normal = 1000;
inline constexpr std::uint16_t going_away = 1001;
inline constexpr std::uint16_t protocol_error = 1002;
inline constexpr std::uint16_t no_status = 1005;     // never sent: "the close frame had no code"
inline constexpr std::uint16_t abnormal = 1006;      // never sent: "no close frame at all"
inline constexpr std::uint16_t invalid_data = 1007;  // a text message that is not UTF-8
inline constexpr std::uint16_t policy_violation = 1008;
inline constexpr std::uint16_t too_big = 1009;
inline constexpr std::uint16_t internal_error = 1011;
inline constexpr std::uint16_t try_again_later = 1013;
}  // namespace close_code

class FrameError : public std::runtime_error {
 public:
  FrameError(std::uint16_t code, const std::string& message)
      : std::runtime_error(message), m_code(code) {}
  std::uint16_t code() const { return m_code; }

 private:
  std::uint16_t m_code;
};

struct FrameHeader {
  bool fin = true;
  Opcode opcode = Opcode::binary;
  bool masked = false;
  std::uint64_t length = 0;            // of the payload
  std::array<std::uint8_t, 4> mask{};  // when masked
  std::size_t size = 0;                // of the header itself, 2 to 14 bytes

  bool is_control() const { return (static_cast<std::uint8_t>(opcode) & 0x8) != 0; }
};

// The header at the start of `bytes`, or nullopt when `bytes` holds only part of it. `masked`
// says what the direction requires (true: frames from a client). Throws FrameError.
std::optional<FrameHeader> parse_frame_header(std::string_view bytes, bool masked);

// The header of a frame of `length` payload bytes; with `mask`, the MASK bit and the key (the
// payload must then be masked with mask_payload).
std::string frame_header(Opcode opcode, bool fin, std::uint64_t length,
                         const std::array<std::uint8_t, 4>* mask = nullptr);

// XORs `n` bytes with the key, `offset` being the position of data[0] in the frame's payload.
void mask_payload(char* data, std::size_t n, const std::array<std::uint8_t, 4>& mask,
                  std::uint64_t offset);

// A close frame's payload: the code (big-endian) and the reason, cut to 123 bytes on a UTF-8
// character boundary.
std::string close_payload(std::uint16_t code, std::string_view reason);

struct Close {
  std::uint16_t code = close_code::no_status;
  std::string reason;
};
// Reads a close frame's payload; throws FrameError (1002) for a 1-byte payload, a code that may
// not be sent (below 1000, 1004 to 1006, 1015, 1016 to 2999) and FrameError (1007) for a reason
// that is not UTF-8.
Close parse_close_payload(std::string_view payload);

// Sec-WebSocket-Accept for a client's Sec-WebSocket-Key: base64(SHA-1(key + the RFC's GUID)).
std::string accept_key(std::string_view client_key);
// A random Sec-WebSocket-Key (16 random bytes, base64).
std::string make_client_key();
// A random masking key.
std::array<std::uint8_t, 4> make_mask();

bool is_utf8(std::string_view text);

}  // namespace eq::serve::ws
