#pragma once
// The HTTP front of eq-serve for the openvla and openvla-oft protocols (cpp-httplib, Debian's
// libcpp-httplib-dev): listens as the policy server would and forwards each POST /act to the
// upstream server (http:// or https://) through OpenvlaStep (openvla_protocol.hpp), with the
// client's authentication header fields (kHttpForwardedFields) and nothing else of its
// request's headers.
//
// Routes: POST /act (the servers' only route; the upstream gets the same path), GET /act (405,
// as FastAPI), GET /healthz (200 "OK", the proxy's own: it does not ask the upstream). Answers
// (ProtocolError's kinds; man eq-serve(1), ERRORS, has the table with the real servers'):
//   success                     200, the mapped action in the server's encoding;
//   malformed body              422 {"detail": [...]} as FastAPI words it;
//   undecodable json-numpy      400 {"detail": "There was an error parsing the body"};
//   invalid request             200 "error" (the servers' answer when their handler fails);
//   the server's own failure    its answer passed on as it is ("error", or its status and
//                               body: a 400 for a member the proxy did not decode, a 500);
//   server down, garbage        502 {"detail": "eq-serve: ..."}; 504 when it did not answer
//                               within upstream_timeout;
//   body over the limit         413 {"detail": "..."}, and the connection closed: a body with a
//                               Content-Length over it is refused from that, any other
//                               (chunked) is counted as it arrives and refused at the limit,
//                               so the proxy never holds more than the limit;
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

// The request header fields passed on to the server.
inline constexpr const char* kHttpForwardedFields[] = {"Authorization", "Cookie", "X-API-Key"};

struct HttpFrontOptions {
  std::string host = "127.0.0.1";
  int port = 8000;               // 0: any free port
  std::string upstream;          // http://HOST:PORT or https://HOST:PORT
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
