// The websocket wire format (lib/eq/serve/websocket_frame.hpp) against RFC 6455's own examples
// (section 1.3: the accept key; section 5.7: frames), and the header rules of section 5.2.
#include <gtest/gtest.h>

#include <string>

#include "eq/error.hpp"
#include "eq/serve/http_head.hpp"
#include "eq/serve/member_path.hpp"
#include "eq/serve/websocket_frame.hpp"

namespace {

namespace ws = eq::serve::ws;

std::string bytes(std::initializer_list<int> list) {
  std::string out;
  for (const int b : list) {
    out.push_back(static_cast<char>(b));
  }
  return out;
}

TEST(WebsocketFrame, TheRfcsExamples) {
  EXPECT_EQ(ws::accept_key("dGhlIHNhbXBsZSBub25jZQ=="), "s3pPLMBiTxaQ9kYGzzhZRbK+xOo=");
  // A single-frame unmasked text message "Hello".
  const std::string hello = bytes({0x81, 0x05}) + "Hello";
  auto h = ws::parse_frame_header(hello, false);
  ASSERT_TRUE(h);
  EXPECT_TRUE(h->fin);
  EXPECT_EQ(h->opcode, ws::Opcode::text);
  EXPECT_EQ(h->length, 5u);
  EXPECT_EQ(h->size, 2u);
  EXPECT_EQ(ws::frame_header(ws::Opcode::text, true, 5) + "Hello", hello);
  // The same masked, from a client.
  std::string masked = bytes({0x81, 0x85, 0x37, 0xfa, 0x21, 0x3d, 0x7f, 0x9f, 0x4d, 0x51, 0x58});
  h = ws::parse_frame_header(masked, true);
  ASSERT_TRUE(h);
  EXPECT_TRUE(h->masked);
  EXPECT_EQ(h->size, 6u);
  std::string payload = masked.substr(6);
  ws::mask_payload(payload.data(), payload.size(), h->mask, 0);
  EXPECT_EQ(payload, "Hello");
  // Masking in pieces (any offset) gives the same bytes.
  std::string pieces = masked.substr(6);
  ws::mask_payload(pieces.data(), 2, h->mask, 0);
  ws::mask_payload(pieces.data() + 2, 3, h->mask, 2);
  EXPECT_EQ(pieces, "Hello");
  // 256 bytes and 64 KiB of binary data: 16-bit and 64-bit lengths.
  EXPECT_EQ(ws::frame_header(ws::Opcode::binary, true, 256), bytes({0x82, 0x7e, 0x01, 0x00}));
  EXPECT_EQ(ws::frame_header(ws::Opcode::binary, true, 65536),
            bytes({0x82, 0x7f, 0, 0, 0, 0, 0, 1, 0, 0}));
  h = ws::parse_frame_header(bytes({0x82, 0x7f, 0, 0, 0, 0, 4, 0, 0, 0}), false);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->length, 1ull << 26);  // 64 MiB, known before any payload byte
  // A ping.
  h = ws::parse_frame_header(bytes({0x89, 0x05}) + "Hello", false);
  ASSERT_TRUE(h);
  EXPECT_TRUE(h->is_control());
}

TEST(WebsocketFrame, PartialHeadersWaitAndViolationsAreRefused) {
  EXPECT_FALSE(ws::parse_frame_header(bytes({0x82}), false));
  EXPECT_FALSE(ws::parse_frame_header(bytes({0x82, 0x7f, 0, 0}), false));
  EXPECT_FALSE(ws::parse_frame_header(bytes({0x82, 0x85, 1, 2}), true));
  const auto code = [](const std::string& header, bool masked) {
    try {
      ws::parse_frame_header(header, masked);
    } catch (const ws::FrameError& e) {
      return static_cast<int>(e.code());
    }
    return 0;
  };
  EXPECT_EQ(code(bytes({0xc2, 0x00}), false), 1002);              // RSV1 without an extension
  EXPECT_EQ(code(bytes({0x83, 0x00}), false), 1002);              // an unknown opcode
  EXPECT_EQ(code(bytes({0x89, 0x7e, 0x00, 0x80}), false), 1002);  // a ping of 128 bytes
  EXPECT_EQ(code(bytes({0x08, 0x00}), false), 1002);              // a fragmented close
  EXPECT_EQ(code(bytes({0x82, 0x00}), true), 1002);               // unmasked, from a client
  EXPECT_EQ(code(bytes({0x82, 0x80, 1, 2, 3, 4}), false), 1002);  // masked, from a server
  EXPECT_EQ(code(bytes({0x82, 0x7f, 0x80, 0, 0, 0, 0, 0, 0, 0}), false), 1002);
}

TEST(WebsocketFrame, ClosePayloads) {
  const std::string payload = ws::close_payload(1009, "message too big");
  EXPECT_EQ(payload, bytes({0x03, 0xf1}) + "message too big");
  const ws::Close close = ws::parse_close_payload(payload);
  EXPECT_EQ(close.code, 1009);
  EXPECT_EQ(close.reason, "message too big");
  EXPECT_EQ(ws::parse_close_payload("").code, 1005);
  // A long reason is cut to 123 bytes on a character boundary (é is 2 bytes).
  std::string long_reason;
  for (int i = 0; i < 100; ++i) {
    long_reason += "\xc3\xa9";
  }
  const std::string cut = ws::close_payload(1011, long_reason);
  EXPECT_EQ(cut.size(), 2u + 122u);
  EXPECT_TRUE(ws::is_utf8(cut.substr(2)));
  EXPECT_THROW(ws::parse_close_payload(bytes({0x03})), ws::FrameError);
  EXPECT_THROW(ws::parse_close_payload(bytes({0x03, 0xed})), ws::FrameError);  // 1005
  EXPECT_THROW(ws::parse_close_payload(bytes({0x03, 0xe8, 0xff})), ws::FrameError);
}

TEST(WebsocketFrame, Utf8) {
  EXPECT_TRUE(ws::is_utf8("Traceback (most recent call last):\n"));
  EXPECT_TRUE(ws::is_utf8("\xc3\xa9\xe2\x82\xac\xf0\x9f\x98\x80"));
  EXPECT_FALSE(ws::is_utf8("\xc3"));              // cut inside a character
  EXPECT_FALSE(ws::is_utf8("\xc0\xaf"));          // overlong
  EXPECT_FALSE(ws::is_utf8("\xed\xa0\x80"));      // a surrogate
  EXPECT_FALSE(ws::is_utf8("\xf4\x90\x80\x80"));  // past U+10FFFF
}

TEST(HttpHead, Handshakes) {
  const std::string request =
      "GET /v1/realtime/robot/openpi HTTP/1.1\r\nHost: x\r\nUpgrade: websocket\r\n"
      "Connection: keep-alive, Upgrade\r\nAuthorization: Api-Key s3cret\r\n\r\nextra";
  const std::size_t end = eq::serve::http_head_end(request);
  EXPECT_EQ(request.substr(end), "extra");
  const auto head = eq::serve::parse_http_head(request.substr(0, end));
  EXPECT_EQ(eq::serve::parse_request_line(head.start_line).target, "/v1/realtime/robot/openpi");
  EXPECT_TRUE(head.has_token("connection", "upgrade"));
  EXPECT_EQ(head.field("authorization"), std::optional<std::string>("Api-Key s3cret"));
  EXPECT_EQ(eq::serve::http_head_end("GET / HTTP/1.1\r\nHost: x\r\n"), 0u);
  const auto status = eq::serve::parse_status_line("HTTP/1.1 401 Unauthorized");
  EXPECT_EQ(status.status, 401);
  EXPECT_EQ(status.reason, "Unauthorized");
  EXPECT_THROW(eq::serve::parse_status_line("SSH-2.0-OpenSSH"), std::runtime_error);
}

TEST(MemberPath, KeysAndPointers) {
  using eq::serve::MemberPath;
  EXPECT_EQ(MemberPath::parse("observation/image").keys,
            (std::vector<std::string>{"observation/image"}));
  EXPECT_EQ(MemberPath::parse("/images/cam_high").keys,
            (std::vector<std::string>{"images", "cam_high"}));
  EXPECT_EQ(MemberPath::parse("/observation~1image"), MemberPath::parse("observation/image"));
  EXPECT_EQ(MemberPath::parse("observation/image").pointer(), "/observation~1image");
  EXPECT_EQ(MemberPath::parse("/a~0b").keys, (std::vector<std::string>{"a~b"}));
  EXPECT_THROW(MemberPath::parse(""), eq::Error);
  EXPECT_THROW(MemberPath::parse("/images//cam"), eq::Error);
  EXPECT_THROW(MemberPath::parse("/a~2"), eq::Error);
}

}  // namespace
