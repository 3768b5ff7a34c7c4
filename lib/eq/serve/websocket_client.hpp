#pragma once
// The relay's own websocket connection to the upstream server: the URL (ws:// or wss://, a host,
// a port, an optional path), then resolve, connect, TLS (wss://: the system's certificate
// authorities, OpenSSL's default paths, which SSL_CERT_FILE and SSL_CERT_DIR override; the
// server's name or address checked against its certificate; SNI), and the opening handshake
// (RFC 6455 section 4.1) with the header fields the relay passes on.
//
// connect_upstream() reports one outcome:
//   upgraded     101 with the right Sec-WebSocket-Accept: the stream, and any bytes read past
//                the handshake (frames that came with it);
//   refused      the connection could not be made, in a way that a server not listening yet
//                produces (refused, reset, unreachable, timed out, closed before answering):
//                worth trying again;
//   http_answer  the server answered the handshake with another status (401, 403, 404, 426,
//                ...): the status line, the header fields and the body (at most 64 kB), for the
//                relay to hand to its client as they are;
//   failed       anything else (the name does not resolve, TLS or certificate failure, an
//                answer that is not HTTP, a 101 with a wrong accept key, no answer within the
//                timeout): a message saying what.

#include <asio.hpp>
#include <asio/ssl.hpp>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "eq/serve/websocket_peer.hpp"

namespace eq::serve {

struct UpstreamUrl {
  bool tls = false;
  std::string host;  // without brackets for IPv6
  std::string port;
  std::string path;  // with its query; empty when the URL has none (the client's is used)
  std::string text;  // as given

  // Throws std::invalid_argument saying what is wrong.
  static UpstreamUrl parse(const std::string& url);
  std::string host_field() const;  // the Host header: host, and the port unless the default
};

struct UpstreamOutcome {
  enum class Kind { upgraded, refused, http_answer, failed };
  Kind kind = Kind::failed;
  std::unique_ptr<ByteStream> stream;  // upgraded
  std::string already_read;            // upgraded: bytes after the handshake's answer
  std::string protocol;                // upgraded: the Sec-WebSocket-Protocol chosen, if any
  int status = 0;                      // http_answer
  std::string status_line;             // http_answer
  std::vector<std::pair<std::string, std::string>> fields;  // http_answer
  std::string body;                                         // http_answer
  std::string error;                                        // refused, failed
};

// A TLS context for wss:// upstreams: TLS 1.2 or later, peer verification with OpenSSL's
// default certificate paths. Throws std::runtime_error.
std::shared_ptr<asio::ssl::context> make_upstream_tls_context();

// Connects to `url` for the request target `target` with the extra header fields `fields`;
// `done` runs once on the io_context. `tls` is needed for wss:// (null otherwise).
void connect_upstream(asio::io_context& io, std::shared_ptr<asio::ssl::context> tls,
                      const UpstreamUrl& url, const std::string& target,
                      std::vector<std::pair<std::string, std::string>> fields, double timeout,
                      std::function<void(UpstreamOutcome)> done);

}  // namespace eq::serve
