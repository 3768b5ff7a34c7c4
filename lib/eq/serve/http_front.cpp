#include "eq/serve/http_front.hpp"

#include <httplib.h>

#include <atomic>
#include <chrono>
#include <cmath>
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

std::string http_upstream_failure(const httplib::Result& result, const std::string& upstream,
                                  double timeout) {
  switch (result.error()) {
    case httplib::Error::Connection:
      return "cannot connect to the server " + upstream;
    case httplib::Error::ConnectionTimeout:
      return "the server " + upstream + " did not accept the connection within " +
             http_seconds(timeout) + " s";
    case httplib::Error::Read:
      return "the server " + upstream + " did not answer within " + http_seconds(timeout) +
             " s, or closed the connection";
    case httplib::Error::Write:
      return "sending the request to the server " + upstream + " failed";
    default:
      return "the request to the server " + upstream +
             " failed: " + httplib::to_string(result.error());
  }
}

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
  httplib::Server server;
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
  httplib::Result upstream_exchange(const std::string& path, const std::string& body,
                                    std::unique_ptr<httplib::Client>& client) {
    using Clock = std::chrono::steady_clock;
    bool reused = false;
    client = upstreams.take(reused);
    const Clock::time_point sent = Clock::now();
    httplib::Result result = client->Post(path, body, "application/json");
    if (result || !reused)
      return result;
    const httplib::Error error = result.error();
    const double waited = std::chrono::duration<double>(Clock::now() - sent).count();
    if ((error != httplib::Error::Read && error != httplib::Error::Write) ||
        waited >= 0.9 * options.upstream_timeout)
      return result;
    client = upstreams.make_client();
    return client->Post(path, body, "application/json");
  }

  void error_answer(httplib::Response& res, const httplib::Request& req, ProtocolError::Kind kind,
                    const std::string& message) {
    warn(req.method + " " + req.path + " from " + http_client_name(req) + ": " + message);
    if (kind == ProtocolError::Kind::malformed) {
      res.status = 422;
      res.set_content(OJson{{"detail", message}}.dump(), "application/json");
    } else {
      res.status = 200;
      res.set_content("\"error\"", "application/json");
    }
  }

  void act(const httplib::Request& req, httplib::Response& res) {
    using Clock = std::chrono::steady_clock;
    const Clock::time_point start = Clock::now();
    OpenvlaStep::Prepared prepared;
    try {
      prepared = step.prepare(req.body);
    } catch (const ProtocolError& e) {
      return error_answer(res, req, e.kind(), e.what());
    }
    const Clock::duration preparing = Clock::now() - start;
    std::unique_ptr<httplib::Client> client;
    const httplib::Result result = upstream_exchange(req.path, prepared.upstream_body, client);
    if (!result) {
      return error_answer(
          res, req, ProtocolError::Kind::upstream,
          http_upstream_failure(result, options.upstream, options.upstream_timeout));
    }
    if (result->status != 200) {
      return error_answer(
          res, req, ProtocolError::Kind::upstream,
          "the server " + options.upstream + " answered HTTP " + std::to_string(result->status));
    }
    upstreams.give_back(std::move(client));
    StepEntry entry;
    std::string body;
    const Clock::time_point answering = Clock::now();
    try {
      body = step.answer(result->body, prepared, entry);
    } catch (const ProtocolError& e) {
      return error_answer(res, req, e.kind(), e.what());
    }
    entry.proxy_ms =
        std::chrono::duration<double, std::milli>(preparing + (Clock::now() - answering)).count();
    res.status = 200;
    res.set_content(body, "application/json");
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
  impl.server.set_payload_max_length(impl.options.max_request_bytes);
  // Clients keep their connection (requests.Session does): any number of requests on it while
  // it is busy, closed after 1 s idle so that a client holds a thread no longer. Answers go out
  // as a header write and a body write: TCP_NODELAY, or the body can wait for the client's
  // delayed ACK (Nagle).
  impl.server.set_keep_alive_max_count(std::numeric_limits<std::size_t>::max());
  impl.server.set_keep_alive_timeout(1);
  impl.server.set_tcp_nodelay(true);
  impl.server.Post("/act", [&impl](const httplib::Request& req, httplib::Response& res) {
    http_identity_only(req);
    try {
      impl.act(req, res);
    } catch (const std::exception& e) {
      impl.error_answer(res, req, ProtocolError::Kind::invalid, e.what());
    }
  });
  impl.server.Get("/healthz", [](const httplib::Request& req, httplib::Response& res) {
    http_identity_only(req);
    res.set_content("OK\n", "text/plain");
  });
  impl.server.set_error_handler([&impl](const httplib::Request& req, httplib::Response& res) {
    http_identity_only(req);
    if (res.status == 413) {
      const std::string message = "the request is larger than the limit of " +
                                  std::to_string(impl.options.max_request_bytes) +
                                  " bytes (--max-request-bytes)";
      warn(req.method + " " + req.path + " from " + http_client_name(req) + ": " + message);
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
