#include "eq/serve/websocket_client.hpp"

#include <openssl/ssl.h>
#include <openssl/x509v3.h>

#include <chrono>
#include <sstream>
#include <stdexcept>

#include "eq/serve/http_head.hpp"
#include "eq/serve/websocket_frame.hpp"

namespace eq::serve {
namespace {

using Tcp = asio::ip::tcp;
using TlsSocket = asio::ssl::stream<Tcp::socket>;
constexpr std::size_t kBodyMax = 64 * 1024;

class TlsStream : public ByteStream {
 public:
  explicit TlsStream(std::unique_ptr<TlsSocket> socket, std::string remote)
      : m_socket(std::move(socket)), m_remote(std::move(remote)) {}
  void read_some(asio::mutable_buffer buffer, Handler handler) override {
    m_socket->async_read_some(buffer, std::move(handler));
  }
  void write(std::vector<asio::const_buffer> buffers, Handler handler) override {
    asio::async_write(*m_socket, std::move(buffers), std::move(handler));
  }
  void close() override {
    std::error_code ignored;
    m_socket->lowest_layer().shutdown(Tcp::socket::shutdown_both, ignored);
    m_socket->lowest_layer().close(ignored);
  }
  std::string remote() const override { return m_remote; }

 private:
  std::unique_ptr<TlsSocket> m_socket;
  std::string m_remote;
};

bool is_ip_address(const std::string& host) {
  std::error_code ec;
  asio::ip::make_address(host, ec);
  return !ec;
}

// Errors of a server that is not listening yet, or of a network path not up yet.
bool worth_retrying(const std::error_code& ec) {
  return ec == asio::error::connection_refused || ec == asio::error::connection_reset ||
         ec == asio::error::connection_aborted || ec == asio::error::host_unreachable ||
         ec == asio::error::network_unreachable || ec == asio::error::timed_out ||
         ec == asio::error::try_again || ec == asio::error::eof;
}

std::string seconds_text(double seconds) {
  std::ostringstream text;
  text << seconds;
  return text.str();
}

class UpstreamConnect : public std::enable_shared_from_this<UpstreamConnect> {
 public:
  UpstreamConnect(asio::io_context& io, std::shared_ptr<asio::ssl::context> tls, UpstreamUrl url,
                  std::string target, std::vector<std::pair<std::string, std::string>> fields,
                  double timeout, std::function<void(UpstreamOutcome)> done)
      : m_io(io),
        m_tls(std::move(tls)),
        m_url(std::move(url)),
        m_target(std::move(target)),
        m_fields(std::move(fields)),
        m_timeout(timeout),
        m_done(std::move(done)),
        m_resolver(io),
        m_socket(io),
        m_timer(io) {}

  void start() {
    auto self = shared_from_this();
    m_timer.expires_after(std::chrono::milliseconds(static_cast<long long>(m_timeout * 1000.0)));
    m_timer.async_wait([self](const std::error_code& ec) {
      if (!ec && !self->m_finished) {
        self->m_timed_out = true;
        std::error_code ignored;
        self->m_resolver.cancel();
        self->lowest().close(ignored);
      }
    });
    m_resolver.async_resolve(m_url.host, m_url.port,
                             [self](const std::error_code& ec, Tcp::resolver::results_type r) {
                               self->on_resolved(ec, std::move(r));
                             });
  }

 private:
  Tcp::socket& lowest() { return m_tls_socket ? m_tls_socket->next_layer() : m_socket; }

  void fail(UpstreamOutcome::Kind kind, const std::string& error) {
    UpstreamOutcome outcome;
    outcome.kind = kind;
    outcome.error = error;
    finish(std::move(outcome));
  }

  void finish(UpstreamOutcome outcome) {
    if (m_finished) {
      return;
    }
    m_finished = true;
    m_timer.cancel();
    if (outcome.kind != UpstreamOutcome::Kind::upgraded) {
      std::error_code ignored;
      lowest().close(ignored);
    }
    auto done = std::move(m_done);
    done(std::move(outcome));
  }

  void on_resolved(const std::error_code& ec, Tcp::resolver::results_type results) {
    if (m_timed_out) {
      return fail(UpstreamOutcome::Kind::refused,
                  "cannot resolve " + m_url.host + " within " + seconds_text(m_timeout) + " s");
    }
    if (ec) {
      return fail(
          worth_retrying(ec) ? UpstreamOutcome::Kind::refused : UpstreamOutcome::Kind::failed,
          "cannot resolve " + m_url.host + ": " + ec.message());
    }
    auto self = shared_from_this();
    asio::async_connect(m_socket, results, [self](const std::error_code& e, const Tcp::endpoint&) {
      self->on_connected(e);
    });
  }

  void on_connected(const std::error_code& ec) {
    if (m_timed_out) {
      return fail(UpstreamOutcome::Kind::refused,
                  "the connection was not accepted within " + seconds_text(m_timeout) + " s");
    }
    if (ec) {
      return fail(
          worth_retrying(ec) ? UpstreamOutcome::Kind::refused : UpstreamOutcome::Kind::failed,
          ec.message());
    }
    std::error_code ignored;
    m_socket.set_option(Tcp::no_delay(true), ignored);
    const auto endpoint = m_socket.remote_endpoint(ignored);
    m_remote = endpoint.address().to_string() + ":" + std::to_string(endpoint.port());
    if (!m_url.tls) {
      return send_request();
    }
    m_tls_socket = std::make_unique<TlsSocket>(std::move(m_socket), *m_tls);
    SSL* ssl = m_tls_socket->native_handle();
    if (is_ip_address(m_url.host)) {
      X509_VERIFY_PARAM_set1_ip_asc(SSL_get0_param(ssl), m_url.host.c_str());
    } else {
      SSL_set_tlsext_host_name(ssl, m_url.host.c_str());
      SSL_set1_host(ssl, m_url.host.c_str());
    }
    m_tls_socket->set_verify_mode(asio::ssl::verify_peer);
    auto self = shared_from_this();
    m_tls_socket->async_handshake(asio::ssl::stream_base::client,
                                  [self](const std::error_code& e) { self->on_tls(e); });
  }

  void on_tls(const std::error_code& ec) {
    if (m_timed_out) {
      return fail(UpstreamOutcome::Kind::failed,
                  "no TLS handshake within " + seconds_text(m_timeout) + " s");
    }
    if (ec) {
      std::string why = ec.message();
      const long verify = SSL_get_verify_result(m_tls_socket->native_handle());
      if (verify != X509_V_OK) {
        why += std::string(" (") + X509_verify_cert_error_string(verify) + ")";
      }
      return fail(UpstreamOutcome::Kind::failed, "TLS with " + m_url.host + " failed: " + why);
    }
    send_request();
  }

  template <typename Handler>
  void async_write_all(const std::string& data, Handler handler) {
    if (m_tls_socket) {
      asio::async_write(*m_tls_socket, asio::buffer(data), std::move(handler));
    } else {
      asio::async_write(m_socket, asio::buffer(data), std::move(handler));
    }
  }

  template <typename Handler>
  void async_read_some(Handler handler) {
    if (m_tls_socket) {
      m_tls_socket->async_read_some(asio::buffer(m_chunk), std::move(handler));
    } else {
      m_socket.async_read_some(asio::buffer(m_chunk), std::move(handler));
    }
  }

  void send_request() {
    m_key = ws::make_client_key();
    std::string request =
        "GET " + m_target + " HTTP/1.1\r\nHost: " + m_url.host_field() +
        "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: " + m_key +
        "\r\nSec-WebSocket-Version: 13\r\n";
    for (const auto& [name, value] : m_fields) {
      request += name + ": " + value + "\r\n";
    }
    request += "\r\n";
    m_request = std::move(request);
    auto self = shared_from_this();
    async_write_all(m_request, [self](const std::error_code& ec, std::size_t) {
      if (self->m_timed_out || ec) {
        return self->fail(
            UpstreamOutcome::Kind::refused,
            "sending the handshake failed: " + (ec ? ec.message() : std::string("timed out")));
      }
      self->read_head();
    });
  }

  void read_head() {
    auto self = shared_from_this();
    async_read_some([self](const std::error_code& ec, std::size_t n) {
      if (self->m_timed_out) {
        return self->fail(UpstreamOutcome::Kind::failed, "no answer to the handshake within " +
                                                             seconds_text(self->m_timeout) + " s");
      }
      if (ec) {
        return self->fail(worth_retrying(ec) || ec == asio::ssl::error::stream_truncated
                              ? UpstreamOutcome::Kind::refused
                              : UpstreamOutcome::Kind::failed,
                          "the server closed the connection before answering the handshake (" +
                              ec.message() + ")");
      }
      self->m_in.append(self->m_chunk.data(), n);
      const std::size_t end = http_head_end(self->m_in);
      if (end == 0) {
        if (self->m_in.size() > kHttpHeadMax) {
          return self->fail(UpstreamOutcome::Kind::failed,
                            "the server's answer to the handshake has no end of its head");
        }
        return self->read_head();
      }
      self->on_head(end);
    });
  }

  void on_head(std::size_t end) {
    HttpHead head;
    StatusLine status;
    try {
      head = parse_http_head(std::string_view(m_in).substr(0, end));
      status = parse_status_line(head.start_line);
    } catch (const std::exception& e) {
      return fail(UpstreamOutcome::Kind::failed,
                  std::string("the server's answer to the handshake: ") + e.what());
    }
    if (status.status != 101) {
      m_answer.kind = UpstreamOutcome::Kind::http_answer;
      m_answer.status = status.status;
      m_answer.status_line = head.start_line;
      m_answer.fields = head.fields;
      m_answer.body = m_in.substr(end);
      m_body_wanted = kBodyMax;
      if (const auto length = head.field("Content-Length")) {
        try {
          m_body_wanted = std::min<std::size_t>(std::stoul(*length), kBodyMax);
        } catch (const std::exception&) {
        }
      }
      return read_body();
    }
    const auto accept = head.field("Sec-WebSocket-Accept");
    if (!head.has_token("Upgrade", "websocket") || !head.has_token("Connection", "upgrade") ||
        !accept || *accept != ws::accept_key(m_key)) {
      return fail(UpstreamOutcome::Kind::failed,
                  "the server answered 101 without a valid websocket upgrade");
    }
    UpstreamOutcome outcome;
    outcome.kind = UpstreamOutcome::Kind::upgraded;
    outcome.already_read = m_in.substr(end);
    outcome.protocol = head.field("Sec-WebSocket-Protocol").value_or("");
    if (m_tls_socket) {
      outcome.stream = std::make_unique<TlsStream>(std::move(m_tls_socket), m_remote);
    } else {
      outcome.stream = make_tcp_stream(std::move(m_socket));
    }
    finish(std::move(outcome));
  }

  void read_body() {
    if (m_answer.body.size() >= m_body_wanted) {
      m_answer.body.resize(std::min(m_answer.body.size(), m_body_wanted));
      return finish(std::move(m_answer));
    }
    auto self = shared_from_this();
    async_read_some([self](const std::error_code& ec, std::size_t n) {
      if (ec || self->m_timed_out) {
        return self->finish(std::move(self->m_answer));  // what came is the body
      }
      self->m_answer.body.append(self->m_chunk.data(), n);
      self->read_body();
    });
  }

  asio::io_context& m_io;
  std::shared_ptr<asio::ssl::context> m_tls;
  UpstreamUrl m_url;
  std::string m_target;
  std::vector<std::pair<std::string, std::string>> m_fields;
  double m_timeout;
  std::function<void(UpstreamOutcome)> m_done;
  Tcp::resolver m_resolver;
  Tcp::socket m_socket;
  std::unique_ptr<TlsSocket> m_tls_socket;
  asio::steady_timer m_timer;
  std::string m_remote;
  std::string m_key;
  std::string m_request;
  std::string m_in;
  std::array<char, 16 * 1024> m_chunk{};
  UpstreamOutcome m_answer;
  std::size_t m_body_wanted = 0;
  bool m_timed_out = false;
  bool m_finished = false;
};

}  // namespace

UpstreamUrl UpstreamUrl::parse(const std::string& url) {
  UpstreamUrl out;
  out.text = url;
  std::string rest;
  if (url.rfind("ws://", 0) == 0) {
    rest = url.substr(5);
  } else if (url.rfind("wss://", 0) == 0) {
    out.tls = true;
    rest = url.substr(6);
  } else {
    throw std::invalid_argument("not a ws:// or wss:// URL");
  }
  const std::size_t slash = rest.find_first_of("/?");
  std::string authority = rest.substr(0, slash);
  if (slash != std::string::npos) {
    out.path = rest.substr(slash);
    if (out.path[0] == '?') {
      out.path = "/" + out.path;
    }
  }
  if (authority.find('@') != std::string::npos) {
    throw std::invalid_argument("user information in the URL (give credentials as headers)");
  }
  if (!authority.empty() && authority[0] == '[') {
    const std::size_t close = authority.find(']');
    if (close == std::string::npos) {
      throw std::invalid_argument("an IPv6 address without its closing bracket");
    }
    out.host = authority.substr(1, close - 1);
    authority = authority.substr(close + 1);
    if (!authority.empty() && authority[0] != ':') {
      throw std::invalid_argument("text after the IPv6 address");
    }
    out.port = authority.empty() ? "" : authority.substr(1);
  } else {
    const std::size_t colon = authority.rfind(':');
    out.host = authority.substr(0, colon);
    out.port = colon == std::string::npos ? "" : authority.substr(colon + 1);
  }
  if (out.host.empty()) {
    throw std::invalid_argument("no host");
  }
  if (out.port.empty()) {
    out.port = out.tls ? "443" : "80";
  }
  for (const char c : out.port) {
    if (c < '0' || c > '9') {
      throw std::invalid_argument("the port " + out.port + " is not a number");
    }
  }
  if (out.port.size() > 5 || std::stoi(out.port) < 1 || std::stoi(out.port) > 65535) {
    throw std::invalid_argument("the port " + out.port + " is not 1 to 65535");
  }
  return out;
}

std::string UpstreamUrl::host_field() const {
  const std::string name = host.find(':') != std::string::npos ? "[" + host + "]" : host;
  const bool default_port = port == (tls ? "443" : "80");
  return default_port ? name : name + ":" + port;
}

std::shared_ptr<asio::ssl::context> make_upstream_tls_context() {
  auto context = std::make_shared<asio::ssl::context>(asio::ssl::context::tls_client);
  context->set_options(asio::ssl::context::default_workarounds | asio::ssl::context::no_sslv2 |
                       asio::ssl::context::no_sslv3 | asio::ssl::context::no_tlsv1 |
                       asio::ssl::context::no_tlsv1_1);
  std::error_code ec;
  context->set_default_verify_paths(ec);
  if (ec) {
    throw std::runtime_error("cannot load the system's certificate authorities: " + ec.message());
  }
  return context;
}

void connect_upstream(asio::io_context& io, std::shared_ptr<asio::ssl::context> tls,
                      const UpstreamUrl& url, const std::string& target,
                      std::vector<std::pair<std::string, std::string>> fields, double timeout,
                      std::function<void(UpstreamOutcome)> done) {
  auto op = std::make_shared<UpstreamConnect>(io, std::move(tls), url, target, std::move(fields),
                                              timeout, std::move(done));
  op->start();
}

}  // namespace eq::serve
