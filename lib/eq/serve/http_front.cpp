#include "eq/serve/http_front.hpp"

#include <arpa/inet.h>
#include <httplib.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <sstream>
#include <vector>

#include "eq/diagnostics.hpp"
#include "eq/error.hpp"

namespace eq::serve {
namespace {

using OJson = nlohmann::ordered_json;

void http_set_timeout(double seconds, time_t& sec, time_t& usec) {
  sec = static_cast<time_t>(std::floor(seconds));
  usec = static_cast<time_t>(std::lround((seconds - std::floor(seconds)) * 1e6));
}

// "0.5", "30": seconds as the user wrote them.
std::string http_seconds(double seconds) {
  std::ostringstream text;
  text << seconds;
  return text.str();
}

// The policy servers (FastAPI on uvicorn, no compression middleware) answer uncompressed, and so
// does the proxy: cpp-httplib would brotli- or gzip-compress every JSON answer for a client that
// accepts it (requests does), at 1 to 2 ms a step. The server made the Request object
// non-const and hands it to the handlers as const; the header is dropped before the answer is
// written.
void http_identity_only(const httplib::Request& req) {
  const_cast<httplib::Request&>(req).headers.erase("Accept-Encoding");
}

std::string http_client_name(const httplib::Request& req) {
  return req.remote_addr + ":" + std::to_string(req.remote_port);
}

// A failed exchange with the upstream as a gateway answers it: 504 when the server did not
// answer in time, 502 for everything else (down, refused, closed without answering, TLS).
struct HttpUpstreamFailure {
  int status;
  std::string message;
};

HttpUpstreamFailure http_upstream_failure(const httplib::Result& result,
                                          const std::string& upstream, double timeout,
                                          double waited) {
  switch (result.error()) {
    case httplib::Error::Connection:
      return {502, "cannot connect to the server " + upstream};
    case httplib::Error::ConnectionTimeout:
      return {504, "the server " + upstream + " did not accept the connection within " +
                       http_seconds(timeout) + " s"};
    case httplib::Error::Read:
      if (waited >= 0.9 * timeout) {
        return {504, "the server " + upstream + " did not answer within " + http_seconds(timeout) +
                         " s"};
      }
      return {502, "the server " + upstream + " closed the connection without answering"};
    case httplib::Error::Write:
      return {502, "sending the request to the server " + upstream + " failed"};
    case httplib::Error::SSLConnection:
    case httplib::Error::SSLServerVerification:
      return {502,
              "TLS with the server " + upstream + " failed: " + httplib::to_string(result.error())};
    default:
      return {502, "the request to the server " + upstream +
                       " failed: " + httplib::to_string(result.error())};
  }
}

// The client's header fields passed on to the server: its authentication, nothing else.
httplib::Headers http_forwarded(const httplib::Request& req) {
  httplib::Headers out;
  for (const char* name : kHttpForwardedFields) {
    if (req.has_header(name)) {
      out.emplace(name, req.get_header_value(name));
    }
  }
  return out;
}

// --- connections the proxy can close ----------------------------------------------------------
// cpp-httplib keeps a connection after any answer and reads the next request from it: after a
// body refused at the limit, that is the rest of the body, which it would read as one request
// line however long (so its memory grows with what a client sends). The server below serves
// each connection itself, with httplib's own request processing (Server::process_request, its
// protected interface) on a socket stream of its own, and ends the connection when a handler
// asks (http_close_after_answer): it sends what is written, then shuts its side down and reads
// and drops what the client still sends for up to kHttpLingerSeconds (a fixed buffer), so that a
// client still sending its body can read the answer (closing at once would reset the connection
// and lose it), then closes.

constexpr double kHttpLingerSeconds = 2.0;

thread_local bool t_http_close_after_answer = false;

void http_close_after_answer() {
  t_http_close_after_answer = true;
}

// Waits until `fd` is readable (or writable) for at most `seconds`; true when it is.
bool http_wait(int fd, bool write, double seconds) {
  pollfd p{fd, static_cast<short>(write ? POLLOUT : POLLIN), 0};
  const int ms = static_cast<int>(std::lround(seconds * 1000.0));
  for (;;) {
    const int n = ::poll(&p, 1, ms);
    if (n < 0 && errno == EINTR) {
      continue;
    }
    return n > 0;
  }
}

std::string http_address(const sockaddr_storage& a, int& port) {
  char text[INET6_ADDRSTRLEN] = {0};
  if (a.ss_family == AF_INET) {
    const auto* v4 = reinterpret_cast<const sockaddr_in*>(&a);
    ::inet_ntop(AF_INET, &v4->sin_addr, text, sizeof text);
    port = ntohs(v4->sin_port);
  } else if (a.ss_family == AF_INET6) {
    const auto* v6 = reinterpret_cast<const sockaddr_in6*>(&a);
    ::inet_ntop(AF_INET6, &v6->sin6_addr, text, sizeof text);
    port = ntohs(v6->sin6_port);
  }
  return text;
}

// A connected socket as httplib's Stream: reads through a buffer of 256 kB (httplib reads a
// request's head a byte at a time, its body 4 kB at a time), each read and write waiting at
// most its timeout, and only when the socket is not ready.
class HttpSocketStream : public httplib::Stream {
 public:
  HttpSocketStream(int fd, double read_timeout, double write_timeout)
      : m_fd(fd), m_read_timeout(read_timeout), m_write_timeout(write_timeout) {}

  bool is_readable() const override {
    return m_begin < m_end || http_wait(m_fd, false, m_read_timeout);
  }
  bool is_writable() const override { return http_wait(m_fd, true, m_write_timeout); }

  ssize_t read(char* ptr, size_t size) override {
    if (m_begin == m_end) {
      // What has arrived is read at once; only when nothing has, wait (one poll, not one a
      // read).
      ssize_t n = ::recv(m_fd, m_buffer.data(), m_buffer.size(), MSG_DONTWAIT);
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
        if (!http_wait(m_fd, false, m_read_timeout)) {
          return -1;
        }
        n = ::recv(m_fd, m_buffer.data(), m_buffer.size(), 0);
      }
      if (n <= 0) {
        return n;
      }
      m_begin = 0;
      m_end = static_cast<std::size_t>(n);
    }
    const std::size_t n = std::min(size, m_end - m_begin);
    std::memcpy(ptr, m_buffer.data() + m_begin, n);
    m_begin += n;
    return static_cast<ssize_t>(n);
  }

  ssize_t write(const char* ptr, size_t size) override {
    const ssize_t n = ::send(m_fd, ptr, size, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n >= 0 || (errno != EAGAIN && errno != EWOULDBLOCK)) {
      return n;
    }
    if (!http_wait(m_fd, true, m_write_timeout)) {
      return -1;
    }
    return ::send(m_fd, ptr, size, MSG_NOSIGNAL);
  }

  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    sockaddr_storage a{};
    socklen_t len = sizeof a;
    if (::getpeername(m_fd, reinterpret_cast<sockaddr*>(&a), &len) == 0) {
      ip = http_address(a, port);
    }
  }

  void get_local_ip_and_port(std::string& ip, int& port) const override {
    sockaddr_storage a{};
    socklen_t len = sizeof a;
    if (::getsockname(m_fd, reinterpret_cast<sockaddr*>(&a), &len) == 0) {
      ip = http_address(a, port);
    }
  }

  socket_t socket() const override { return m_fd; }

  // Bytes already read past the last request (a pipelined next request).
  bool buffered() const { return m_begin < m_end; }

 private:
  int m_fd;
  double m_read_timeout;
  double m_write_timeout;
  std::array<char, 256 * 1024> m_buffer{};
  std::size_t m_begin = 0;
  std::size_t m_end = 0;
};

class HttpProxyServer : public httplib::Server {
 public:
  void set_timeouts(double read_seconds, double write_seconds, double keep_alive_seconds,
                    std::size_t keep_alive_max) {
    m_read = read_seconds;
    m_write = write_seconds;
    m_keep_alive = keep_alive_seconds;
    m_keep_alive_max = keep_alive_max;
  }

 private:
  // httplib's keep-alive loop (its process_server_socket), with the ending above.
  bool process_and_close_socket(socket_t sock) override {
    HttpSocketStream stream(sock, m_read, m_write);
    bool ok = true;
    bool linger = false;
    for (std::size_t count = m_keep_alive_max; count > 0; --count) {
      if (!stream.buffered() && !wait_for_request(sock)) {
        break;
      }
      t_http_close_after_answer = false;
      bool connection_closed = false;
      ok = process_request(stream, count == 1, connection_closed, nullptr);
      if (t_http_close_after_answer) {
        linger = true;
        break;
      }
      if (!ok || connection_closed) {
        break;
      }
    }
    t_http_close_after_answer = false;
    ::shutdown(sock, SHUT_WR);
    if (linger) {
      std::array<char, 64 * 1024> sink{};
      const auto until =
          std::chrono::steady_clock::now() +
          std::chrono::milliseconds(static_cast<long long>(kHttpLingerSeconds * 1000));
      while (std::chrono::steady_clock::now() < until && http_wait(sock, false, 0.1)) {
        if (::recv(sock, sink.data(), sink.size(), 0) <= 0) {
          break;
        }
      }
    }
    ::close(sock);
    return ok;
  }

  // The next request's first byte, within the keep-alive timeout, while the server runs.
  bool wait_for_request(socket_t sock) const {
    const auto until = std::chrono::steady_clock::now() +
                       std::chrono::milliseconds(static_cast<long long>(m_keep_alive * 1000));
    while (svr_sock_ != INVALID_SOCKET && std::chrono::steady_clock::now() < until) {
      if (http_wait(sock, false, 0.1)) {
        return true;
      }
    }
    return false;
  }

  double m_read = 5;
  double m_write = 5;
  double m_keep_alive = 1;
  std::size_t m_keep_alive_max = 5;
};

// Upstream connections kept open between requests (HTTP/1.1 keep-alive): a request takes an
// idle client or makes one, and gives it back when the exchange succeeded, so there are at most
// as many connections as requests served at once. A client whose exchange failed is dropped
// with its socket. httplib::Client itself checks before each request that the server has not
// closed the idle socket meanwhile (uvicorn closes idle ones after 5 s), and reconnects; but a
// server can close it in the instant between that check and the request (the keep-alive race),
// which fails the exchange before any answer arrives: such a request is sent once more, on a
// new connection (upstream_exchange below).
class HttpUpstreamPool {
 public:
  explicit HttpUpstreamPool(const HttpFrontOptions& options) : m_options(options) {}

  // An idle client if there is one (`reused` true), else a new one.
  std::unique_ptr<httplib::Client> take(bool& reused) {
    {
      const std::lock_guard<std::mutex> lock(m_mutex);
      if (!m_idle.empty()) {
        std::unique_ptr<httplib::Client> client = std::move(m_idle.back());
        m_idle.pop_back();
        reused = true;
        return client;
      }
    }
    reused = false;
    return make_client();
  }

  // A client with a connection of its own, never one of the idle ones.
  std::unique_ptr<httplib::Client> make_client() const {
    auto client = std::make_unique<httplib::Client>(m_options.upstream);
    time_t sec = 0;
    time_t usec = 0;
    http_set_timeout(m_options.upstream_timeout, sec, usec);
    client->set_connection_timeout(sec, usec);
    client->set_read_timeout(sec, usec);
    client->set_write_timeout(sec, usec);
    client->set_keep_alive(true);
    // The request goes out as a header write and a body write: without TCP_NODELAY the body's
    // last segment can wait for the server's delayed ACK of the previous one (Nagle).
    client->set_tcp_nodelay(true);
    return client;
  }

  void give_back(std::unique_ptr<httplib::Client> client) {
    const std::lock_guard<std::mutex> lock(m_mutex);
    m_idle.push_back(std::move(client));
  }

 private:
  const HttpFrontOptions& m_options;
  std::mutex m_mutex;
  std::vector<std::unique_ptr<httplib::Client>> m_idle;
};

}  // namespace

struct HttpFront::Impl {
  HttpFrontOptions options;
  const OpenvlaStep& step;
  StepLog* log;
  HttpProxyServer server;
  HttpUpstreamPool upstreams{options};
  std::atomic<bool> stopped{false};

  Impl(HttpFrontOptions o, const OpenvlaStep& s, StepLog* l)
      : options(std::move(o)), step(s), log(l) {}

  // POSTs `body` to the upstream on a pooled connection and leaves in `client` the client
  // that made the last attempt. A failure to send, or a connection closed before any answer,
  // on a connection that was reused from the pool, and sooner than the timeout, is the
  // keep-alive race: the request is sent once more on a new connection. A failure on a new
  // connection, a refused connection and a timeout are not retried (the policy servers' /act
  // is a stateless inference: a request the server had read and then dropped is safe to send
  // again).
  httplib::Result upstream_exchange(const std::string& path, const httplib::Headers& headers,
                                    const std::string& body,
                                    std::unique_ptr<httplib::Client>& client, double& waited) {
    using Clock = std::chrono::steady_clock;
    bool reused = false;
    client = upstreams.take(reused);
    Clock::time_point sent = Clock::now();
    httplib::Result result = client->Post(path, headers, body, "application/json");
    waited = std::chrono::duration<double>(Clock::now() - sent).count();
    if (result || !reused)
      return result;
    const httplib::Error error = result.error();
    if ((error != httplib::Error::Read && error != httplib::Error::Write) ||
        waited >= 0.9 * options.upstream_timeout)
      return result;
    client = upstreams.make_client();
    sent = Clock::now();
    result = client->Post(path, headers, body, "application/json");
    waited = std::chrono::duration<double>(Clock::now() - sent).count();
    return result;
  }

  void report(const httplib::Request& req, const std::string& message) const {
    warn(req.method + " " + req.path + " from " + http_client_name(req) + ": " + message);
  }

  // The answer for a request that failed before or after the server, in the form the real
  // server gives for the same failure (protocol_error.hpp; man eq-serve(1), ERRORS).
  void error_answer(httplib::Response& res, const httplib::Request& req, const ProtocolError& e) {
    report(req, e.what());
    switch (e.kind()) {
      case ProtocolError::Kind::malformed:
        res.status = 422;
        res.set_content(e.body(), "application/json");
        return;
      case ProtocolError::Kind::undecodable:
        res.status = 400;
        res.set_content(R"({"detail":"There was an error parsing the body"})", "application/json");
        return;
      case ProtocolError::Kind::invalid:
      case ProtocolError::Kind::relayed:
        res.status = 200;
        res.set_content("\"error\"", "application/json");
        return;
      case ProtocolError::Kind::upstream:
        gateway_answer(res, 502, e.what());
        return;
    }
  }

  static void gateway_answer(httplib::Response& res, int status, const std::string& message) {
    res.status = status;
    res.set_content(OJson{{"detail", "eq-serve: " + message}}.dump(), "application/json");
  }

  // Reads the body as it arrives, whatever its framing (Content-Length, chunked, up to the end
  // of the connection), and stops at `max_request_bytes`: false then, with the 413 answer set
  // and the connection to be closed (its remaining bytes are never read).
  bool read_body(const httplib::Request& req, httplib::Response& res,
                 const httplib::ContentReader& reader, std::string& body) {
    bool over = false;
    const std::size_t limit = options.max_request_bytes;
    const bool complete = reader([&](const char* data, std::size_t n) {
      if (n > limit - body.size()) {
        over = true;
        return false;
      }
      body.append(data, n);
      return true;
    });
    if (complete && !over) {
      return true;
    }
    if (over || res.status == 413) {
      const std::string message = "the request is larger than the limit of " +
                                  std::to_string(limit) + " bytes (--max-request-bytes)";
      report(req, message);
      res.status = 413;
      res.set_header("Connection", "close");
      http_close_after_answer();
      res.set_content(OJson{{"detail", message}}.dump(), "application/json");
      return false;
    }
    report(req, "reading the request body failed (the connection ended, or a bad chunk)");
    res.status = 400;
    res.set_header("Connection", "close");
    http_close_after_answer();
    res.set_content(R"({"detail":"There was an error parsing the body"})", "application/json");
    return false;
  }

  void act(const httplib::Request& req, httplib::Response& res,
           const httplib::ContentReader& reader) {
    using Clock = std::chrono::steady_clock;
    std::string body;
    if (!read_body(req, res, reader, body)) {
      return;
    }
    const Clock::time_point start = Clock::now();
    OpenvlaStep::Prepared prepared;
    try {
      prepared = step.prepare(body, req.get_header_value("Content-Type"));
    } catch (const ProtocolError& e) {
      return error_answer(res, req, e);
    }
    body.clear();
    body.shrink_to_fit();
    const Clock::duration preparing = Clock::now() - start;
    std::unique_ptr<httplib::Client> client;
    double waited = 0;
    const httplib::Result result =
        upstream_exchange(req.path, http_forwarded(req), prepared.upstream_body, client, waited);
    if (!result) {
      const HttpUpstreamFailure failure =
          http_upstream_failure(result, options.upstream, options.upstream_timeout, waited);
      report(req, failure.message);
      return gateway_answer(res, failure.status, failure.message);
    }
    upstreams.give_back(std::move(client));
    if (result->status != 200) {
      // The server's own refusal (its 400 or 422 for a member the proxy passed on, a 500):
      // passed on as it is.
      report(req, "the server " + options.upstream + " answered HTTP " +
                      std::to_string(result->status) + ": passed on");
      res.status = result->status;
      for (const char* name : {"WWW-Authenticate", "Allow", "Retry-After"}) {
        if (result->has_header(name)) {
          res.set_header(name, result->get_header_value(name));
        }
      }
      res.set_content(result->body, result->has_header("Content-Type")
                                        ? result->get_header_value("Content-Type").c_str()
                                        : "application/json");
      return;
    }
    StepEntry entry;
    std::string answer;
    const Clock::time_point answering = Clock::now();
    try {
      answer = step.answer(result->body, prepared, entry);
    } catch (const ProtocolError& e) {
      if (e.kind() == ProtocolError::Kind::relayed) {
        report(req, e.what());
        res.status = 200;
        res.set_content(result->body, "application/json");
        return;
      }
      return error_answer(res, req, e);
    }
    entry.proxy_ms =
        std::chrono::duration<double, std::milli>(preparing + (Clock::now() - answering)).count();
    res.status = 200;
    res.set_content(answer, "application/json");
    if (log) {
      log->push(std::move(entry));
    }
  }
};

HttpFront::HttpFront(HttpFrontOptions options, const OpenvlaStep& step, StepLog* log)
    : m_impl(std::make_unique<Impl>(std::move(options), step, log)) {
  Impl& impl = *m_impl;
  const int threads = impl.options.threads;
  impl.server.new_task_queue = [threads] {
    return new httplib::ThreadPool(static_cast<size_t>(threads));
  };
  // Bodies with a Content-Length over the limit are refused from it by cpp-httplib (413); the
  // others are counted as they arrive (read_body).
  impl.server.set_payload_max_length(impl.options.max_request_bytes);
  // Clients keep their connection (requests.Session does): any number of requests on it while
  // it is busy, closed after 1 s idle so that a client holds a thread no longer. Answers go out
  // as a header write and a body write: TCP_NODELAY, or the body can wait for the client's
  // delayed ACK (Nagle).
  impl.server.set_timeouts(5, 5, 1, std::numeric_limits<std::size_t>::max());
  impl.server.set_tcp_nodelay(true);
  impl.server.Post("/act", [&impl](const httplib::Request& req, httplib::Response& res,
                                   const httplib::ContentReader& reader) {
    http_identity_only(req);
    try {
      impl.act(req, res, reader);
    } catch (const std::exception& e) {
      impl.error_answer(res, req, ProtocolError(ProtocolError::Kind::invalid, e.what()));
    }
  });
  // FastAPI's answer for a route without that method.
  impl.server.Get("/act", [](const httplib::Request& req, httplib::Response& res) {
    http_identity_only(req);
    res.status = 405;
    res.set_header("Allow", "POST");
    res.set_content(R"({"detail":"Method Not Allowed"})", "application/json");
  });
  impl.server.Get("/healthz", [](const httplib::Request& req, httplib::Response& res) {
    http_identity_only(req);
    res.set_content("OK\n", "text/plain");
  });
  impl.server.set_error_handler([&impl](const httplib::Request& req, httplib::Response& res) {
    http_identity_only(req);
    if (res.status == 413 && res.body.empty()) {
      const std::string message = "the request is larger than the limit of " +
                                  std::to_string(impl.options.max_request_bytes) +
                                  " bytes (--max-request-bytes)";
      impl.report(req, message);
      res.set_content(OJson{{"detail", message}}.dump(), "application/json");
    } else if (res.body.empty()) {
      res.set_content(OJson{{"detail", res.status == 404 ? "Not Found" : "error"}}.dump(),
                      "application/json");
    }
  });
}

HttpFront::~HttpFront() = default;

int HttpFront::bind() {
  Impl& impl = *m_impl;
  if (impl.options.port == 0) {
    const int port = impl.server.bind_to_any_port(impl.options.host);
    if (port < 0) {
      throw Error("cannot listen on " + impl.options.host + " (any port)");
    }
    return port;
  }
  if (!impl.server.bind_to_port(impl.options.host, impl.options.port)) {
    throw Error("cannot listen on " + impl.options.host + ":" + std::to_string(impl.options.port) +
                " (in use, or not an address of this host)");
  }
  return impl.options.port;
}

void HttpFront::run() {
  Impl& impl = *m_impl;
  if (impl.stopped) {
    return;
  }
  if (!impl.server.listen_after_bind() && !impl.stopped) {
    throw Error("listening failed");
  }
}

void HttpFront::stop() {
  m_impl->stopped = true;
  m_impl->server.stop();
}

}  // namespace eq::serve
