#pragma once
// The head of an HTTP/1.1 message (start line and header fields, up to the blank line), as the
// websocket relay reads and writes it for the opening handshakes (RFC 6455 section 4; RFC 9112):
// a client's upgrade request, the upstream's answer to the relay's own.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace eq::serve {

// The longest head the relay reads (the request line, the headers): more is refused.
inline constexpr std::size_t kHttpHeadMax = 64 * 1024;

struct HttpHead {
  std::string start_line;
  std::vector<std::pair<std::string, std::string>> fields;  // names as sent, values trimmed

  // The first field of that name (case-insensitive), or nullopt.
  std::optional<std::string> field(std::string_view name) const;
  // True when a field of that name holds `token` in its comma-separated list (case-insensitive:
  // "Connection: keep-alive, Upgrade" has "upgrade").
  bool has_token(std::string_view name, std::string_view token) const;
};

// The position just past the blank line ending the head in `bytes`, or 0 when it has not come
// yet.
std::size_t http_head_end(std::string_view bytes);

// Parses `head` (the bytes up to and including the blank line; lines end in CRLF or LF). Throws
// std::runtime_error for a head without a start line or with a field line without a colon.
HttpHead parse_http_head(std::string_view head);

struct RequestLine {
  std::string method;
  std::string target;
  std::string version;
};
// "GET /path HTTP/1.1"; throws std::runtime_error.
RequestLine parse_request_line(const std::string& line);

struct StatusLine {
  std::string version;
  int status = 0;
  std::string reason;
};
// "HTTP/1.1 101 Switching Protocols"; throws std::runtime_error.
StatusLine parse_status_line(const std::string& line);

bool iequals(std::string_view a, std::string_view b);

}  // namespace eq::serve
