#pragma once
// The websocket front of eq-serve for the openpi protocol (websocketpp on standalone asio,
// Debian's libwebsocketpp-dev and libasio-dev): each client connection gets its own connection
// to the upstream server; the server's messages before the first request (openpi's metadata)
// pass to the client unchanged; then each binary request goes through `hooks.request` to the
// server and each answer through `hooks.answer` back, in order.
//
// Errors take openpi's form (websocket_policy_server.py): a text message saying what is wrong,
// then a close with 1011 (internal error), and one stderr line through `hooks.report`:
//   a request the hook refuses (it throws: not msgpack, no image, a bad array), a text request;
//   a server that is down (the client's connection is closed that way right after it opened),
//   does not send its metadata or an answer within `timeout` seconds, answers with a text
//   message (its traceback: passed on as it is), closes, or answers what the hook refuses.
// A message over `max_message_bytes` is refused by websocketpp from its frame header, before it
// is read, with the close code 1009 (message too big). GET /healthz answers 200 "OK".
//
// Concurrency: one thread runs both endpoints, so the hooks (canonicalization, answer mapping)
// of all connections run one at a time; a connection's server works while others are served,
// so several clients' inferences overlap upstream. stop() (thread-safe) stops listening, closes
// every connection with 1001 (going away) and lets run() return.
//
// This header and websocket_relay.cpp are C++17 (websocketpp 0.8 does not compile as C++20):
// the hooks see only standard types.

#include <cstddef>
#include <functional>
#include <memory>
#include <string>

namespace eq::serve {

struct RelayOptions {
  std::string host = "127.0.0.1";
  int port = 8000;       // 0: any free port
  std::string upstream;  // ws://HOST:PORT
  double timeout = 30;   // seconds
  std::size_t max_message_bytes = 64u << 20;
};

struct RelayHooks {
  // The message for the server; `state` is handed to answer() with the server's answer. Throws
  // std::exception to refuse the request (its what() goes to the client and stderr).
  std::function<std::string(const std::string& request, std::shared_ptr<void>& state)> request;
  std::function<std::string(const std::string& answer, const std::shared_ptr<void>& state)> answer;
  std::function<void(const std::string& message)> report;
};

class WebsocketRelay {
 public:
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
