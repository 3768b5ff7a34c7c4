#pragma once
// The HTTP front of eq-serve for the openvla and openvla-oft protocols (cpp-httplib, Debian's
// libcpp-httplib-dev): listens as the policy server would and forwards each POST /act to the
// upstream server through OpenvlaStep (openvla_protocol.hpp).
//
// Routes: POST /act (the servers' only route; the upstream gets the same path), GET /healthz
// (200 "OK", the proxy's own: it does not ask the upstream). Answers:
//   success                    200, the mapped action in the server's encoding;
//   malformed body             422 {"detail": "..."} (FastAPI's status for a body it cannot parse);
//   invalid request, upstream  200 "error" (what the servers answer when their handler fails:
//     down, timeout, garbage   clients cannot rely on the status code);
//   body over the limit        413 {"detail": "..."}, refused from its Content-Length before the
//                              body is read;
// and every failure is one stderr line "eq-serve: POST /act from ADDR: message".
//
// Concurrency: `threads` client connections are served at once (cpp-httplib's thread pool; a
// connection is kept alive for any number of requests and holds its thread until it has been
// idle for 1 s); each request in flight has an upstream connection of its own, taken from a
// keep-alive pool, so upstream calls overlap; canonicalization is serialized
// (equivariant_step.hpp). Answers are never compressed (the servers' are not), and every socket
// has TCP_NODELAY. run() returns after stop(): the listening socket is closed and the requests
// in flight are answered first.

#include <cstddef>
#include <functional>
#include <memory>
#include <string>

#include "eq/serve/openvla_protocol.hpp"
#include "eq/serve/step_log.hpp"

namespace eq::serve {

struct HttpFrontOptions {
  std::string host = "127.0.0.1";
  int port = 8000;               // 0: any free port
  std::string upstream;          // http://HOST:PORT
  double upstream_timeout = 30;  // seconds, for connecting, sending and the answer
  int threads = 4;
  std::size_t max_request_bytes = 64u << 20;
};

class HttpFront {
 public:
  HttpFront(HttpFrontOptions options, const OpenvlaStep& step, StepLog* log);
  ~HttpFront();
  HttpFront(const HttpFront&) = delete;
  HttpFront& operator=(const HttpFront&) = delete;

  // Binds; returns the port (the one chosen for port 0). Throws eq::Error naming host and port.
  int bind();
  // Serves until stop(); throws eq::Error when listening fails.
  void run();
  // Thread-safe; may be called before run() starts.
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> m_impl;
};

}  // namespace eq::serve
