#pragma once
// The websocket front of eq-serve for the openpi protocol (RFC 6455 on standalone asio, Debian's
// libasio-dev; TLS to wss:// upstreams with OpenSSL): each client connection gets its own
// connection to the upstream server, opened with the client's request target (or the path of
// the upstream URL, when it has one) and the client's authentication header fields
// (kForwardedFields); then the server's messages before the first request (openpi's metadata)
// pass to the client unchanged, and each binary request goes through `hooks.request` to the
// server and each answer through `hooks.answer` back, in order.
//
// Opening: the client's handshake is answered with the upstream's: 101 once the upstream has
// accepted the relay's own handshake, or the upstream's refusal (its status line, fields and
// body: 401, 403, 404, ...) as it is. While the upstream refuses connections (a server still
// loading its checkpoint, or not started yet) the client's handshake is accepted and the relay
// tries again, every 0.25 s growing to 2 s, for up to `wait` seconds; the client waits for its
// first message, the metadata, as it would wait for a server that is starting, and gets it as
// soon as the server answers; no other message is sent before it. When the wait runs out the
// client's connection is closed with 1013 (try again later) and the reason. An upstream that
// cannot be reached for any other reason (its name does not resolve, TLS or its certificate
// fails) answers the handshake 502 with the reason, or, once accepted, closes with 1011.
//
// Errors after opening take openpi's form (websocket_policy_server.py): a text message saying
// what is wrong, then a close with 1011 (internal error), and one stderr line through
// `hooks.report`: a request the hook refuses (it throws), a server that does not answer within
// `timeout` seconds or answers what the hook refuses. What the server itself sends is passed on
// as it is: its text messages (openpi's traceback), and its close, with its code and reason
// (1011 after a traceback, 1000 when vLLM-Omni closes an idle connection). A client message over
// `max_message_bytes` is refused by its frame header with the close code 1009 (message too big),
// cleanly at any size (websocket_peer.hpp). Text messages from the client pass to the server
// untouched (openpi answers them with its traceback). GET /healthz answers 200 "OK\n"; any other
// request that is not a websocket upgrade 426.
//
// Concurrency: one thread runs every connection, so the hooks (canonicalization, answer
// mapping) of all connections run one at a time; a connection's server works while others are
// served, so several clients' inferences overlap upstream. stop() (thread-safe) stops listening,
// closes every connection with 1001 (going away) and lets run() return.

#include <cstddef>
#include <functional>
#include <memory>
#include <string>

namespace eq::serve {

// The handshake fields passed from the client to the upstream, and nothing else of the client's
// request: authentication (Authorization: openpi's "Api-Key KEY", or "Bearer TOKEN"; a Cookie;
// an X-API-Key) and the subprotocols asked for.
inline constexpr const char* kForwardedFields[] = {"Authorization", "Cookie", "X-API-Key",
                                                   "Sec-WebSocket-Protocol"};

struct RelayOptions {
  std::string host = "127.0.0.1";
  int port = 8000;       // 0: any free port
  std::string upstream;  // ws://HOST:PORT[/PATH] or wss://...
  double timeout = 30;   // seconds: connecting (each attempt), the metadata, each answer
  double wait = 600;     // seconds to keep trying an upstream that refuses connections
  std::size_t max_message_bytes = 64u << 20;
};

struct RelayHooks {
  // The message for the server; `state` is handed to answer() with the server's answer; with
  // `passthrough` set the answer goes back untouched (answer() is not called). Throws
  // std::exception to refuse the request (its what() goes to the client and stderr).
  std::function<std::string(const std::string& request, std::shared_ptr<void>& state,
                            bool& passthrough)>
      request;
  std::function<std::string(const std::string& answer, const std::shared_ptr<void>& state)> answer;
  std::function<void(const std::string& message)> report;
};

class WebsocketRelay {
 public:
  // Throws std::invalid_argument for an upstream URL that is not ws:// or wss://, and
  // std::runtime_error when TLS cannot be set up.
  WebsocketRelay(RelayOptions options, RelayHooks hooks);
  ~WebsocketRelay();
  WebsocketRelay(const WebsocketRelay&) = delete;
  WebsocketRelay& operator=(const WebsocketRelay&) = delete;

  // Binds; returns the port. Throws std::runtime_error naming host and port.
  int bind();
  void run();
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> m_impl;
};

}  // namespace eq::serve
