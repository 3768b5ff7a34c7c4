#include "eq/serve/websocket_relay.hpp"

#include <algorithm>
#include <asio.hpp>
#include <chrono>
#include <deque>
#include <set>
#include <sstream>
#include <stdexcept>

#include "eq/serve/http_head.hpp"
#include "eq/serve/websocket_client.hpp"
#include "eq/serve/websocket_frame.hpp"
#include "eq/serve/websocket_peer.hpp"

namespace eq::serve {
namespace {

using Tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;
namespace cc = ws::close_code;

constexpr double kHandshakeSeconds = 10;  // for the client's handshake request to arrive
constexpr double kHoldSeconds = 5;        // the client's handshake waits for the upstream's
constexpr double kCloseSeconds = 5;       // the closing handshake, between two bytes
constexpr std::size_t kWaitingMax = 16;   // requests held while the server is not there yet
constexpr const char* kTracebackReason =
    "Internal server error. Traceback included in previous frame.";

std::string relay_seconds(double seconds) {
  std::ostringstream text;
  text << seconds;
  return text.str();
}

std::chrono::milliseconds relay_ms(double seconds) {
  return std::chrono::milliseconds(static_cast<long long>(seconds * 1000.0));
}

// The last non-empty line of a traceback (the exception and its message), for one stderr line.
std::string relay_last_line(const std::string& text) {
  const std::size_t end = text.find_last_not_of("\r\n ");
  if (end == std::string::npos) {
    return text;
  }
  const std::size_t newline = text.rfind('\n', end);
  const std::size_t begin = newline == std::string::npos ? 0 : newline + 1;
  return text.substr(begin, end + 1 - begin);
}

std::string http_response(int status, const std::string& reason,
                          const std::vector<std::pair<std::string, std::string>>& fields,
                          const std::string& body) {
  std::string out = "HTTP/1.1 " + std::to_string(status) + " " + reason + "\r\n";
  for (const auto& [name, value] : fields) {
    out += name + ": " + value + "\r\n";
  }
  out += "Content-Length: " + std::to_string(body.size()) + "\r\nConnection: close\r\n\r\n";
  out += body;
  return out;
}

struct PendingAnswer {
  std::shared_ptr<void> state;
  bool passthrough = false;
};

}  // namespace

struct WebsocketRelay::Impl {
  struct Session;

  RelayOptions options;
  RelayHooks hooks;
  UpstreamUrl upstream;
  std::shared_ptr<asio::ssl::context> tls;
  asio::io_context io;
  Tcp::acceptor acceptor{io};
  std::set<std::shared_ptr<Session>> sessions;
  bool stopping = false;
  std::shared_ptr<asio::steady_timer> deadline;  // of stop()

  Impl(RelayOptions relay_options, RelayHooks relay_hooks)
      : options(std::move(relay_options)), hooks(std::move(relay_hooks)) {
    upstream = UpstreamUrl::parse(options.upstream);
    if (upstream.tls) {
      tls = make_upstream_tls_context();
    }
  }

  void accept() {
    acceptor.async_accept([this](const std::error_code& ec, Tcp::socket socket) {
      if (stopping || !acceptor.is_open()) {
        return;
      }
      if (!ec) {
        std::error_code ignored;
        socket.set_option(Tcp::no_delay(true), ignored);
        auto session = std::make_shared<Session>(*this, std::move(socket));
        sessions.insert(session);
        session->read_head();
      }
      accept();
    });
  }

  void forget(const std::shared_ptr<Session>& session) {
    sessions.erase(session);
    if (stopping && sessions.empty() && deadline) {
      deadline->cancel();
    }
  }

  struct Session : std::enable_shared_from_this<Session> {
    Impl& impl;
    Tcp::socket socket;
    std::string peer;
    std::string in;  // the client's handshake, then the bytes after it
    std::array<char, 16 * 1024> chunk{};
    std::string target;
    std::string client_key;
    std::vector<std::pair<std::string, std::string>> forwarded;
    std::string response;   // a handshake answer being written
    bool answered = false;  // the client's handshake has been answered
    bool over = false;
    bool reported_waiting = false;
    Clock::time_point first_attempt;
    double backoff = 0.25;
    std::shared_ptr<WsPeer> client;
    std::shared_ptr<WsPeer> server;
    bool metadata_seen = false;
    std::deque<std::pair<ws::Opcode, std::string>> waiting;
    std::deque<PendingAnswer> pending;
    asio::steady_timer phase_timer;   // the handshake's arrival, the hold, the retries
    asio::steady_timer answer_timer;  // the metadata, each answer

    Session(Impl& owner, Tcp::socket s)
        : impl(owner), socket(std::move(s)), phase_timer(owner.io), answer_timer(owner.io) {
      std::error_code ec;
      const auto endpoint = socket.remote_endpoint(ec);
      peer = ec ? std::string("?")
                : endpoint.address().to_string() + ":" + std::to_string(endpoint.port());
    }

    void report(const std::string& message) const {
      impl.hooks.report("websocket from " + peer + ": " + message);
    }

    // --- the client's handshake ------------------------------------------------------------

    void read_head() {
      auto self = shared_from_this();
      phase_timer.expires_after(relay_ms(kHandshakeSeconds));
      phase_timer.async_wait([self](const std::error_code& ec) {
        if (!ec && !self->answered && !self->over) {
          self->drop();
        }
      });
      read_head_more();
    }

    void read_head_more() {
      auto self = shared_from_this();
      socket.async_read_some(asio::buffer(chunk), [self](const std::error_code& ec, std::size_t n) {
        if (self->over) {
          return;
        }
        if (ec) {
          return self->drop();
        }
        self->in.append(self->chunk.data(), n);
        const std::size_t end = http_head_end(self->in);
        if (end == 0) {
          if (self->in.size() > kHttpHeadMax) {
            return self->answer_plain(431, "Request Header Fields Too Large",
                                      "the request's head is larger than 64 kB\n");
          }
          return self->read_head_more();
        }
        self->phase_timer.cancel();
        self->on_head(end);
      });
    }

    void on_head(std::size_t end) {
      HttpHead head;
      RequestLine line;
      try {
        head = parse_http_head(std::string_view(in).substr(0, end));
        line = parse_request_line(head.start_line);
      } catch (const std::exception& e) {
        return answer_plain(400, "Bad Request", std::string(e.what()) + "\n");
      }
      in.erase(0, end);
      target = line.target;
      const std::string path = target.substr(0, target.find('?'));
      if (path == "/healthz") {
        return answer_plain(200, "OK", "OK\n");
      }
      const auto key = head.field("Sec-WebSocket-Key");
      if (line.method != "GET" || !head.has_token("Upgrade", "websocket") ||
          !head.has_token("Connection", "upgrade") || !key || key->empty()) {
        return answer_plain(426, "Upgrade Required",
                            "Failed to open a WebSocket connection: not a websocket upgrade "
                            "request.\n",
                            {{"Upgrade", "websocket"}});
      }
      if (head.field("Sec-WebSocket-Version").value_or("") != "13") {
        return answer_plain(426, "Upgrade Required",
                            "Failed to open a WebSocket connection: unsupported version.\n",
                            {{"Sec-WebSocket-Version", "13"}});
      }
      client_key = *key;
      for (const char* name : kForwardedFields) {
        if (const auto value = head.field(name)) {
          forwarded.emplace_back(name, *value);
        }
      }
      first_attempt = Clock::now();
      attempt();
    }

    // A plain HTTP answer before any upgrade, then the end of the connection.
    void answer_plain(int status, const std::string& reason, const std::string& body,
                      std::vector<std::pair<std::string, std::string>> fields = {}) {
      fields.insert(fields.begin(), {"Content-Type", "text/plain; charset=utf-8"});
      write_and_drop(http_response(status, reason, fields, body));
    }

    void write_and_drop(std::string text) {
      answered = true;
      response = std::move(text);
      auto self = shared_from_this();
      asio::async_write(socket, asio::buffer(response),
                        [self](const std::error_code&, std::size_t) { self->drop(); });
    }

    // Ends a connection that is not (or no longer) a websocket.
    void drop() {
      if (over) {
        return;
      }
      over = true;
      phase_timer.cancel();
      answer_timer.cancel();
      std::error_code ignored;
      socket.shutdown(Tcp::socket::shutdown_both, ignored);
      socket.close(ignored);
      impl.forget(shared_from_this());
    }

    // --- the upstream connection -------------------------------------------------------------

    std::string upstream_target() const {
      return impl.upstream.path.empty() ? target : impl.upstream.path;
    }

    void attempt() {
      auto self = shared_from_this();
      connect_upstream(impl.io, impl.tls, impl.upstream, upstream_target(), forwarded,
                       impl.options.timeout,
                       [self](UpstreamOutcome outcome) { self->on_upstream(std::move(outcome)); });
      if (!answered) {
        phase_timer.expires_after(relay_ms(kHoldSeconds));
        phase_timer.async_wait([self](const std::error_code& ec) {
          if (!ec && !self->answered && !self->over) {
            self->accept_client("");
          }
        });
      }
    }

    void on_upstream(UpstreamOutcome outcome) {
      if (over || impl.stopping) {
        if (outcome.stream) {
          outcome.stream->close();
        }
        return;
      }
      phase_timer.cancel();
      using Kind = UpstreamOutcome::Kind;
      switch (outcome.kind) {
        case Kind::upgraded:
          return on_upgraded(std::move(outcome));
        case Kind::refused:
          return on_refused(outcome.error);
        case Kind::http_answer:
          return on_refusal(outcome);
        case Kind::failed:
          report("cannot connect to the server " + impl.upstream.text + ": " + outcome.error);
          if (!answered) {
            return answer_plain(502, "Bad Gateway",
                                "eq-serve: cannot connect to the server " + impl.upstream.text +
                                    ": " + outcome.error + "\n");
          }
          return close_client(cc::internal_error,
                              "eq-serve: cannot connect to the server: " + outcome.error);
      }
    }

    void on_upgraded(UpstreamOutcome outcome) {
      if (!answered) {
        accept_client(outcome.protocol);
      }
      std::weak_ptr<Session> weak = shared_from_this();
      server = std::make_shared<WsPeer>(impl.io, std::move(outcome.stream), WsPeer::Role::client,
                                        impl.options.max_message_bytes, kCloseSeconds);
      WsEvents events;
      events.message = [weak](ws::Opcode opcode, std::string payload) {
        if (auto s = weak.lock())
          s->on_server_message(opcode, std::move(payload));
      };
      events.too_big = [weak](std::uint64_t size) {
        if (auto s = weak.lock())
          s->fail(
              "the server's message of " + std::to_string(size) + " bytes is over the limit of " +
              std::to_string(s->impl.options.max_message_bytes) + " bytes (--max-request-bytes)");
      };
      events.closed = [weak](const ws::Close& close, const std::string& error) {
        if (auto s = weak.lock())
          s->on_server_closed(close, error);
      };
      server->start(std::move(events), std::move(outcome.already_read));
      arm_answer("send its metadata");
    }

    void on_refused(const std::string& error) {
      const double waited = std::chrono::duration<double>(Clock::now() - first_attempt).count();
      if (!answered) {
        accept_client("");
      }
      if (waited >= impl.options.wait) {
        report("the server " + impl.upstream.text + " did not accept a connection within " +
               relay_seconds(impl.options.wait) + " s (--upstream-wait): " + error);
        return close_client(cc::try_again_later,
                            "eq-serve: the server did not accept a connection within " +
                                relay_seconds(impl.options.wait) + " s: " + error);
      }
      if (!reported_waiting) {
        reported_waiting = true;
        report("the server " + impl.upstream.text + " is not accepting connections yet (" + error +
               "): trying again for up to " + relay_seconds(impl.options.wait) +
               " s (--upstream-wait)");
      }
      auto self = shared_from_this();
      phase_timer.expires_after(relay_ms(backoff));
      backoff = std::min(backoff * 2, 2.0);
      phase_timer.async_wait([self](const std::error_code& ec) {
        if (!ec && !self->over) {
          self->attempt();
        }
      });
    }

    // The upstream answered the handshake with something else than 101.
    void on_refusal(const UpstreamOutcome& outcome) {
      report("the server " + impl.upstream.text +
             " refused the connection: " + outcome.status_line);
      if (answered) {
        return close_client(cc::policy_violation,
                            "eq-serve: the server refused the connection: " + outcome.status_line);
      }
      std::vector<std::pair<std::string, std::string>> fields;
      for (const auto& [name, value] : outcome.fields) {
        for (const char* keep : {"Content-Type", "WWW-Authenticate", "Retry-After", "Location",
                                 "Sec-WebSocket-Version"}) {
          if (iequals(name, keep)) {
            fields.emplace_back(name, value);
          }
        }
      }
      const std::size_t space = outcome.status_line.find(' ', outcome.status_line.find(' ') + 1);
      const std::string reason =
          space == std::string::npos ? std::string() : outcome.status_line.substr(space + 1);
      write_and_drop(http_response(outcome.status, reason, fields, outcome.body));
    }

    // --- the client's websocket -------------------------------------------------------------

    void accept_client(const std::string& protocol) {
      answered = true;
      std::string text =
          "HTTP/1.1 101 Switching Protocols\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
          "Sec-WebSocket-Accept: " +
          ws::accept_key(client_key) + "\r\n";
      if (!protocol.empty()) {
        text += "Sec-WebSocket-Protocol: " + protocol + "\r\n";
      }
      text += "\r\n";
      // The answer goes out first, on the socket, then the peer takes the socket over: nothing
      // else is written before the write completes (the peer queues behind it on the same
      // strand of one thread, and asio writes a short buffer to a fresh socket at once).
      std::error_code ec;
      asio::write(socket, asio::buffer(text), ec);
      if (ec) {
        return drop();
      }
      std::weak_ptr<Session> weak = shared_from_this();
      client = std::make_shared<WsPeer>(impl.io, make_tcp_stream(std::move(socket)),
                                        WsPeer::Role::server, impl.options.max_message_bytes,
                                        kCloseSeconds);
      WsEvents events;
      events.message = [weak](ws::Opcode opcode, std::string payload) {
        if (auto s = weak.lock())
          s->on_client_message(opcode, std::move(payload));
      };
      events.too_big = [weak](std::uint64_t size) {
        if (auto s = weak.lock())
          s->report("a message of " + std::to_string(size) + " bytes, over the limit of " +
                    std::to_string(s->impl.options.max_message_bytes) +
                    " bytes (--max-request-bytes): closed with 1009");
      };
      events.closed = [weak](const ws::Close&, const std::string&) {
        if (auto s = weak.lock())
          s->end();
      };
      client->start(std::move(events), std::move(in));
    }

    void on_client_message(ws::Opcode opcode, std::string payload) {
      if (!server || !metadata_seen) {
        if (waiting.size() >= kWaitingMax) {
          return close_client(cc::policy_violation,
                              "eq-serve: too many requests before the server answered");
        }
        waiting.emplace_back(opcode, std::move(payload));
        return;
      }
      forward(opcode, std::move(payload));
    }

    void forward(ws::Opcode opcode, std::string payload) {
      PendingAnswer entry;
      std::string message;
      if (opcode == ws::Opcode::text) {
        entry.passthrough = true;  // the server answers a text request as it does
        message = std::move(payload);
      } else {
        try {
          message = impl.hooks.request(payload, entry.state, entry.passthrough);
        } catch (const std::exception& e) {
          return fail(e.what());
        }
      }
      server->send(opcode, std::move(message));
      pending.push_back(std::move(entry));
      if (pending.size() == 1) {
        arm_answer("answer");
      }
    }

    // --- the server's side -------------------------------------------------------------------

    void arm_answer(const std::string& what) {
      auto self = shared_from_this();
      answer_timer.expires_after(relay_ms(impl.options.timeout));
      answer_timer.async_wait([self, what](const std::error_code& ec) {
        if (!ec && !self->over) {
          self->fail("the server " + self->impl.upstream.text + " did not " + what + " within " +
                     relay_seconds(self->impl.options.timeout) + " s");
        }
      });
    }

    void on_server_message(ws::Opcode opcode, std::string payload) {
      if (over || !client) {
        return;
      }
      if (!metadata_seen) {
        answer_timer.cancel();
        metadata_seen = true;
        client->send(opcode, std::move(payload));
        while (!waiting.empty() && !over) {
          auto [op, message] = std::move(waiting.front());
          waiting.pop_front();
          forward(op, std::move(message));
        }
        return;
      }
      if (pending.empty()) {
        return fail("the server sent a message nobody asked for");
      }
      PendingAnswer entry = std::move(pending.front());
      pending.pop_front();
      answer_timer.cancel();
      if (!pending.empty()) {
        arm_answer("answer");
      }
      if (opcode == ws::Opcode::text) {
        // The server's own error (openpi: its traceback), passed on; its close follows.
        report("the server answered an error: " + relay_last_line(payload));
        client->send(ws::Opcode::text, std::move(payload));
        return;
      }
      if (entry.passthrough) {
        client->send(opcode, std::move(payload));
        return;
      }
      std::string answer;
      try {
        answer = impl.hooks.answer(payload, entry.state);
      } catch (const std::exception& e) {
        return fail(e.what());
      }
      client->send(ws::Opcode::binary, std::move(answer));
    }

    void on_server_closed(const ws::Close& close, const std::string& error) {
      if (over || !client) {
        return;
      }
      answer_timer.cancel();
      if (close.code == cc::abnormal) {
        report("the server " + impl.upstream.text +
               " closed the connection without a close frame (" + error + ")");
        return close_client(cc::internal_error,
                            "eq-serve: the server closed the connection without a close frame");
      }
      if (close.code != cc::normal && close.code != cc::going_away) {
        report("the server " + impl.upstream.text + " closed the connection (" +
               std::to_string(close.code) + (close.reason.empty() ? "" : " " + close.reason) + ")");
      }
      close_client(close.code, close.reason);
    }

    // --- ending ------------------------------------------------------------------------------

    // openpi's error form: the text, then a close with 1011; the upstream closed too.
    void fail(const std::string& message) {
      if (over) {
        return;
      }
      report(message);
      if (client) {
        client->send(ws::Opcode::text, "eq-serve: " + message);
      }
      close_client(cc::internal_error, kTracebackReason);
    }

    void close_client(std::uint16_t code, const std::string& reason) {
      if (server) {
        server->close(cc::going_away, "");
      }
      if (client) {
        client->close(code, reason);
      } else {
        drop();
      }
    }

    // The client's connection is over.
    void end() {
      if (over) {
        return;
      }
      over = true;
      phase_timer.cancel();
      answer_timer.cancel();
      if (server) {
        server->close(cc::normal, "");
      }
      impl.forget(shared_from_this());
    }
  };
};

WebsocketRelay::WebsocketRelay(RelayOptions options, RelayHooks hooks)
    : m_impl(std::make_unique<Impl>(std::move(options), std::move(hooks))) {}

WebsocketRelay::~WebsocketRelay() = default;

int WebsocketRelay::bind() {
  Impl& impl = *m_impl;
  std::error_code ec;
  const auto address = asio::ip::make_address(impl.options.host, ec);
  if (ec) {
    throw std::runtime_error("cannot listen on " + impl.options.host + ": not an address");
  }
  const Tcp::endpoint endpoint(address, static_cast<unsigned short>(impl.options.port));
  impl.acceptor.open(endpoint.protocol(), ec);
  if (!ec) {
    impl.acceptor.set_option(Tcp::acceptor::reuse_address(true), ec);
  }
  if (!ec) {
    impl.acceptor.bind(endpoint, ec);
  }
  if (!ec) {
    impl.acceptor.listen(asio::socket_base::max_listen_connections, ec);
  }
  if (ec) {
    throw std::runtime_error("cannot listen on " + impl.options.host + ":" +
                             std::to_string(impl.options.port) + " (" + ec.message() + ")");
  }
  impl.accept();
  return impl.acceptor.local_endpoint(ec).port();
}

void WebsocketRelay::run() {
  m_impl->io.run();
}

void WebsocketRelay::stop() {
  Impl& impl = *m_impl;
  asio::post(impl.io, [&impl] {
    if (impl.stopping)
      return;
    impl.stopping = true;
    std::error_code ec;
    impl.acceptor.close(ec);
    // Connections that do not finish their closing handshake in time are dropped.
    impl.deadline = std::make_shared<asio::steady_timer>(impl.io, std::chrono::seconds(3));
    impl.deadline->async_wait([&impl](const std::error_code& timer) {
      if (!timer)
        impl.io.stop();
    });
    const auto sessions = impl.sessions;  // closing erases from the set
    for (const auto& s : sessions) {
      if (s->client) {
        s->close_client(cc::going_away, "eq-serve is stopping");
      } else {
        s->drop();
      }
    }
    if (impl.sessions.empty())
      impl.deadline->cancel();
  });
}

}  // namespace eq::serve
