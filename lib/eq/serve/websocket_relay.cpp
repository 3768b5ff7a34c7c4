#include "eq/serve/websocket_relay.hpp"

#include <websocketpp/client.hpp>
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/config/asio_no_tls_client.hpp>
#include <websocketpp/server.hpp>

#include <chrono>
#include <deque>
#include <map>
#include <sstream>
#include <stdexcept>

namespace eq::serve {
namespace {

using WsServer = websocketpp::server<websocketpp::config::asio>;
using WsClient = websocketpp::client<websocketpp::config::asio_client>;
using websocketpp::connection_hdl;
namespace wsclose = websocketpp::close::status;
constexpr auto kBinary = websocketpp::frame::opcode::binary;
constexpr auto kText = websocketpp::frame::opcode::text;

std::string relay_seconds(double seconds) {
  std::ostringstream text;
  text << seconds;
  return text.str();
}

// The last non-empty line of a traceback (the exception and its message), for one stderr line.
std::string relay_last_line(const std::string& text) {
  std::size_t end = text.find_last_not_of("\r\n ");
  if (end == std::string::npos) {
    return text;
  }
  const std::size_t begin = text.rfind('\n', end);
  return text.substr(begin == std::string::npos ? 0 : begin + 1,
                     end + 1 - (begin == std::string::npos ? 0 : begin + 1));
}

struct RelaySession {
  connection_hdl client;
  WsClient::connection_ptr upstream;
  std::string peer;
  bool metadata_seen = false;
  bool closed = false;
  std::deque<std::string> waiting;            // requests before the metadata came
  std::deque<std::shared_ptr<void>> pending;  // states of requests sent, in order
  std::unique_ptr<asio::steady_timer> timer;
};

}  // namespace

struct WebsocketRelay::Impl {
  RelayOptions options;
  RelayHooks hooks;
  asio::io_context io;
  WsServer server;
  WsClient client;
  std::map<connection_hdl, std::shared_ptr<RelaySession>, std::owner_less<connection_hdl>> sessions;
  bool stopping = false;
  std::shared_ptr<asio::steady_timer> deadline;  // of stop()

  Impl(RelayOptions relay_options, RelayHooks relay_hooks)
      : options(std::move(relay_options)), hooks(std::move(relay_hooks)) {
    server.clear_access_channels(websocketpp::log::alevel::all);
    server.clear_error_channels(websocketpp::log::elevel::all);
    client.clear_access_channels(websocketpp::log::alevel::all);
    client.clear_error_channels(websocketpp::log::elevel::all);
    server.init_asio(&io);
    client.init_asio(&io);
    server.set_reuse_addr(true);
    server.set_max_message_size(options.max_message_bytes);
    client.set_max_message_size(options.max_message_bytes);
    // Messages go out in several writes (frame header, payload): TCP_NODELAY on both sockets,
    // or a write can wait for the peer's delayed ACK (Nagle), as Python's websockets has it.
    server.set_socket_init_handler([](connection_hdl, asio::ip::tcp::socket& socket) {
      std::error_code ignored;
      socket.set_option(asio::ip::tcp::no_delay(true), ignored);
    });
    client.set_socket_init_handler([](connection_hdl, asio::ip::tcp::socket& socket) {
      std::error_code ignored;
      socket.set_option(asio::ip::tcp::no_delay(true), ignored);
    });
    server.set_open_handler([this](connection_hdl h) { on_open(h); });
    server.set_message_handler(
        [this](connection_hdl h, WsServer::message_ptr m) { on_client_message(h, m); });
    server.set_close_handler([this](connection_hdl h) { on_client_closed(h); });
    server.set_fail_handler([this](connection_hdl h) { sessions.erase(h); });
    server.set_http_handler([this](connection_hdl h) {
      auto con = server.get_con_from_hdl(h);
      if (con->get_resource() == "/healthz") {
        con->set_status(websocketpp::http::status_code::ok);
        con->set_body("OK\n");
      } else {
        con->set_status(websocketpp::http::status_code::not_found);
        con->set_body("Not Found\n");
      }
    });
  }

  std::chrono::milliseconds timeout() const {
    return std::chrono::milliseconds(static_cast<long long>(options.timeout * 1000.0));
  }

  void arm(const std::shared_ptr<RelaySession>& s, const std::string& what) {
    s->timer->expires_after(timeout());
    std::weak_ptr<RelaySession> weak = s;
    s->timer->async_wait([this, weak, what](const std::error_code& ec) {
      auto session = weak.lock();
      if (!ec && session && !session->closed) {
        fail(session, "the server " + options.upstream + " did not " + what + " within " +
                          relay_seconds(options.timeout) + " s");
      }
    });
  }

  // openpi's error form: the text, then a close with 1011; the upstream closed too.
  void fail(const std::shared_ptr<RelaySession>& s, const std::string& message,
            bool text_already_sent = false) {
    if (s->closed) {
      return;
    }
    s->closed = true;
    hooks.report("websocket from " + s->peer + ": " + message);
    std::error_code ec;
    s->timer->cancel();
    if (!text_already_sent) {
      server.send(s->client, "eq-serve: " + message, kText, ec);
    }
    server.close(s->client, wsclose::internal_endpoint_error,
                 "Internal server error. Traceback included in previous frame.", ec);
    close_upstream(s, wsclose::going_away);
  }

  void close_upstream(const std::shared_ptr<RelaySession>& s,
                      websocketpp::close::status::value code) {
    if (s->upstream && s->upstream->get_state() == websocketpp::session::state::open) {
      std::error_code ec;
      s->upstream->close(code, "", ec);
    }
  }

  void on_open(connection_hdl h) {
    auto s = std::make_shared<RelaySession>();
    s->client = h;
    s->timer = std::make_unique<asio::steady_timer>(io);
    {
      auto con = server.get_con_from_hdl(h);
      s->peer = con->get_remote_endpoint();
    }
    sessions[h] = s;
    std::error_code ec;
    s->upstream = client.get_connection(options.upstream, ec);
    if (ec) {
      return fail(s, "cannot connect to the server " + options.upstream + ": " + ec.message());
    }
    std::weak_ptr<RelaySession> weak = s;
    s->upstream->set_open_handshake_timeout(static_cast<long>(timeout().count()));
    s->upstream->set_message_handler([this, weak](connection_hdl, WsClient::message_ptr m) {
      if (auto session = weak.lock())
        on_upstream_message(session, m);
    });
    s->upstream->set_fail_handler([this, weak](connection_hdl) {
      auto session = weak.lock();
      if (session && !session->closed) {
        fail(session, "cannot connect to the server " + options.upstream + ": " +
                          session->upstream->get_ec().message());
      }
    });
    s->upstream->set_close_handler([this, weak](connection_hdl) {
      auto session = weak.lock();
      if (session && !session->closed) {
        fail(session, "the server " + options.upstream + " closed the connection (" +
                          std::to_string(session->upstream->get_remote_close_code()) + ")");
      }
    });
    client.connect(s->upstream);
    arm(s, "send its metadata");
  }

  void forward(const std::shared_ptr<RelaySession>& s, const std::string& request) {
    std::shared_ptr<void> state;
    std::string message;
    try {
      message = hooks.request(request, state);
    } catch (const std::exception& e) {
      return fail(s, e.what());
    }
    const std::error_code ec = s->upstream->send(message, kBinary);
    if (ec) {
      return fail(s, "sending the request to the server failed: " + ec.message());
    }
    s->pending.push_back(std::move(state));
    if (s->pending.size() == 1) {
      arm(s, "answer");
    }
  }

  void on_client_message(connection_hdl h, WsServer::message_ptr m) {
    const auto it = sessions.find(h);
    if (it == sessions.end() || it->second->closed) {
      return;
    }
    auto s = it->second;
    if (m->get_opcode() != kBinary) {
      return fail(s, "a text message: requests are binary msgpack maps");
    }
    if (!s->metadata_seen) {
      s->waiting.push_back(m->get_payload());
      return;
    }
    forward(s, m->get_payload());
  }

  void on_upstream_message(const std::shared_ptr<RelaySession>& s, WsClient::message_ptr m) {
    if (s->closed) {
      return;
    }
    std::error_code ec;
    if (m->get_opcode() == kText) {
      // The server's own error (its traceback): passed on, then the same close.
      server.send(s->client, m->get_payload(), kText, ec);
      return fail(s, "the server answered an error: " + relay_last_line(m->get_payload()), true);
    }
    if (!s->metadata_seen) {
      s->metadata_seen = true;
      s->timer->cancel();
      server.send(s->client, m->get_payload(), kBinary, ec);
      while (!s->waiting.empty() && !s->closed) {
        std::string request = std::move(s->waiting.front());
        s->waiting.pop_front();
        forward(s, request);
      }
      return;
    }
    if (s->pending.empty()) {
      return fail(s, "the server sent a message nobody asked for");
    }
    std::shared_ptr<void> state = std::move(s->pending.front());
    s->pending.pop_front();
    s->timer->cancel();
    if (!s->pending.empty()) {
      arm(s, "answer");
    }
    std::string answer;
    try {
      answer = hooks.answer(m->get_payload(), state);
    } catch (const std::exception& e) {
      return fail(s, e.what());
    }
    server.send(s->client, answer, kBinary, ec);
  }

  void on_client_closed(connection_hdl h) {
    const auto it = sessions.find(h);
    if (it == sessions.end()) {
      return;
    }
    auto s = it->second;
    auto con = server.get_con_from_hdl(h);
    if (con->get_local_close_code() == wsclose::message_too_big && !s->closed) {
      hooks.report("websocket from " + s->peer + ": a message larger than the limit of " +
                   std::to_string(options.max_message_bytes) + " bytes (--max-request-bytes)");
    }
    s->closed = true;
    s->timer->cancel();
    close_upstream(s, wsclose::normal);
    sessions.erase(it);
    if (stopping && sessions.empty() && deadline) {
      deadline->cancel();
    }
  }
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
  impl.server.listen(
      asio::ip::tcp::endpoint(address, static_cast<unsigned short>(impl.options.port)), ec);
  if (ec) {
    throw std::runtime_error("cannot listen on " + impl.options.host + ":" +
                             std::to_string(impl.options.port) + " (" + ec.message() + ")");
  }
  impl.server.start_accept(ec);
  if (ec) {
    throw std::runtime_error("cannot accept connections: " + ec.message());
  }
  return impl.server.get_local_endpoint(ec).port();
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
    impl.server.stop_listening(ec);
    for (auto& [hdl, s] : impl.sessions) {
      s->closed = true;
      s->timer->cancel();
      impl.server.close(hdl, wsclose::going_away, "eq-serve is stopping", ec);
      impl.close_upstream(s, wsclose::going_away);
    }
    // Connections that do not finish their closing handshake in time are dropped.
    impl.deadline = std::make_shared<asio::steady_timer>(impl.io, std::chrono::seconds(3));
    impl.deadline->async_wait([&impl](const std::error_code& timer) {
      if (!timer)
        impl.io.stop();
    });
    if (impl.sessions.empty())
      impl.deadline->cancel();
  });
}

}  // namespace eq::serve
