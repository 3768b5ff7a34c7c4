#include "eq/serve/websocket_peer.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>

namespace eq::serve {
namespace {

constexpr std::size_t kReadChunk = 256 * 1024;

class TcpStream : public ByteStream {
 public:
  explicit TcpStream(asio::ip::tcp::socket socket) : m_socket(std::move(socket)) {
    std::error_code ec;
    const auto endpoint = m_socket.remote_endpoint(ec);
    m_remote = ec ? std::string("?")
                  : endpoint.address().to_string() + ":" + std::to_string(endpoint.port());
  }
  void read_some(asio::mutable_buffer buffer, Handler handler) override {
    m_socket.async_read_some(buffer, std::move(handler));
  }
  void write(std::vector<asio::const_buffer> buffers, Handler handler) override {
    asio::async_write(m_socket, std::move(buffers), std::move(handler));
  }
  void close() override {
    std::error_code ignored;
    m_socket.shutdown(asio::ip::tcp::socket::shutdown_both, ignored);
    m_socket.close(ignored);
  }
  std::string remote() const override { return m_remote; }

 private:
  asio::ip::tcp::socket m_socket;
  std::string m_remote;
};

}  // namespace

std::unique_ptr<ByteStream> make_tcp_stream(asio::ip::tcp::socket socket) {
  return std::make_unique<TcpStream>(std::move(socket));
}

WsPeer::WsPeer(asio::io_context& io, std::unique_ptr<ByteStream> stream, Role role,
               std::size_t max_message, double close_timeout)
    : m_io(io),
      m_stream(std::move(stream)),
      m_role(role),
      m_max_message(max_message),
      m_close_timeout(close_timeout),
      m_remote(m_stream->remote()),
      m_close_timer(io) {}

WsPeer::~WsPeer() {
  if (m_stream) {
    m_stream->close();
  }
}

void WsPeer::start(WsEvents events, std::string already_read) {
  m_events = std::move(events);
  m_in = std::move(already_read);
  m_chunk.resize(kReadChunk);
  auto self = shared_from_this();
  // The handshake's extra bytes are processed on the next turn of the loop, after the caller
  // has finished setting up.
  asio::post(m_io, [self] {
    const std::size_t used = self->process(self->m_in.data(), self->m_in.size());
    self->m_in.erase(0, used);
    self->read_more();
  });
}

void WsPeer::read_more() {
  if (m_finished || m_stream_ended || m_reading) {
    return;
  }
  m_reading = true;
  auto self = shared_from_this();
  m_stream->read_some(asio::buffer(m_chunk),
                      [self](const std::error_code& ec, std::size_t n) { self->on_read(ec, n); });
}

void WsPeer::on_read(const std::error_code& ec, std::size_t n) {
  m_reading = false;
  if (m_finished) {
    return;
  }
  if (ec) {
    finish({ws::close_code::abnormal, ""}, ec == asio::error::eof
                                               ? "the connection ended without a close frame"
                                               : "the connection failed: " + ec.message());
    return;
  }
  if (m_close_sent) {
    arm_close_timer();  // the peer is still sending: give it the time to finish
  }
  if (m_in.empty()) {
    // The common case: the chunk is consumed where it was read, only a tail (part of a header
    // or of a control frame) is kept.
    const std::size_t used = process(m_chunk.data(), n);
    if (!m_finished) {
      m_in.assign(m_chunk.data() + used, n - used);
    }
  } else {
    m_in.append(m_chunk.data(), n);
    const std::size_t used = process(m_in.data(), m_in.size());
    m_in.erase(0, used);
  }
  read_more();
}

std::size_t WsPeer::process(const char* data, std::size_t size) {
  std::size_t at = 0;
  try {
    while (!m_finished) {
      if (!m_frame) {
        const std::optional<ws::FrameHeader> header =
            ws::parse_frame_header(std::string_view(data + at, size - at), m_role == Role::server);
        if (!header) {
          break;
        }
        at += header->size;
        m_frame = header;
        m_frame_done = 0;
        if (!header->is_control()) {
          begin_frame(*header);
        }
        if (m_finished) {
          break;
        }
      }
      const std::size_t available = size - at;
      const std::uint64_t remaining = m_frame->length - m_frame_done;
      if (m_frame->is_control()) {
        if (available < remaining) {
          break;
        }
        std::string payload(data + at, static_cast<std::size_t>(remaining));
        if (m_frame->masked) {
          ws::mask_payload(payload.data(), payload.size(), m_frame->mask, 0);
        }
        at += static_cast<std::size_t>(remaining);
        const ws::Opcode opcode = m_frame->opcode;
        m_frame.reset();
        control_frame(opcode, std::move(payload));
        continue;
      }
      const auto take = static_cast<std::size_t>(std::min<std::uint64_t>(available, remaining));
      if (!m_dropping && take > 0) {
        const std::size_t end = m_message.size();
        m_message.append(data + at, take);
        if (m_frame->masked) {
          ws::mask_payload(m_message.data() + end, take, m_frame->mask, m_frame_done);
        }
      }
      at += take;
      m_frame_done += take;
      if (m_frame_done < m_frame->length) {
        break;
      }
      const bool fin = m_frame->fin;
      m_frame.reset();
      if (fin) {
        finish_message();
      }
    }
  } catch (const ws::FrameError& e) {
    protocol_failure(e.code(), e.what());
    return size;  // nothing after a violation is read as frames
  }
  return at;
}

void WsPeer::begin_frame(const ws::FrameHeader& header) {
  if (header.opcode == ws::Opcode::continuation) {
    if (!m_message_type) {
      throw ws::FrameError(ws::close_code::protocol_error,
                           "a continuation frame without a message under way");
    }
  } else {
    if (m_message_type) {
      throw ws::FrameError(ws::close_code::protocol_error, "a new message inside a fragmented one");
    }
    m_message_type = header.opcode;
    m_dropping = m_close_sent;
    m_message.clear();
  }
  if (m_dropping) {
    return;
  }
  const std::uint64_t size = m_message.size() + header.length;
  if (header.length > m_max_message || size > m_max_message) {
    m_dropping = true;
    m_message.clear();
    m_message.shrink_to_fit();
    if (m_events.too_big) {
      m_events.too_big(size);
    }
    close(ws::close_code::too_big,
          "message too big: over the limit of " + std::to_string(m_max_message) + " bytes");
    return;
  }
  m_message.reserve(static_cast<std::size_t>(size));
}

void WsPeer::finish_message() {
  const ws::Opcode type = *m_message_type;
  m_message_type.reset();
  if (m_dropping) {
    m_dropping = false;
    return;
  }
  std::string message = std::move(m_message);
  m_message = std::string();
  if (type == ws::Opcode::text && !ws::is_utf8(message)) {
    protocol_failure(ws::close_code::invalid_data, "a text message that is not UTF-8");
    return;
  }
  if (m_events.message) {
    m_events.message(type, std::move(message));
  }
}

void WsPeer::control_frame(ws::Opcode opcode, std::string payload) {
  if (opcode == ws::Opcode::ping) {
    if (!m_close_sent) {
      queue(ws::Opcode::pong, std::move(payload));
    }
    return;
  }
  if (opcode != ws::Opcode::close) {
    return;  // a pong
  }
  ws::Close close;
  try {
    close = ws::parse_close_payload(payload);
  } catch (const ws::FrameError& e) {
    protocol_failure(e.code(), e.what());
    return;
  }
  m_close_received = true;
  if (!m_close_sent) {
    m_close_sent = true;
    queue(ws::Opcode::close, close.code == ws::close_code::no_status
                                 ? std::string()
                                 : ws::close_payload(close.code, ""));
  }
  finish(close, "");
}

void WsPeer::protocol_failure(std::uint16_t code, const std::string& message) {
  if (m_close_sent) {
    finish({ws::close_code::abnormal, ""}, message);
    return;
  }
  m_dropping = true;
  close(code, message);
}

void WsPeer::send(ws::Opcode opcode, std::string payload) {
  if (m_close_sent || m_finished) {
    return;
  }
  queue(opcode, std::move(payload));
}

void WsPeer::close(std::uint16_t code, const std::string& reason) {
  if (m_close_sent || m_finished) {
    return;
  }
  m_close_sent = true;
  m_dropping = true;
  m_message.clear();
  // 1005 ("no code") is never sent: a close frame without a payload says it.
  queue(ws::Opcode::close,
        code == ws::close_code::no_status ? std::string() : ws::close_payload(code, reason));
  arm_close_timer();
}

void WsPeer::abort(const std::string& why) {
  if (m_finished) {
    return;
  }
  m_out.clear();
  finish({ws::close_code::abnormal, ""}, why);
}

void WsPeer::queue(ws::Opcode opcode, std::string payload) {
  Outgoing out;
  if (m_role == Role::client) {
    const std::array<std::uint8_t, 4> mask = ws::make_mask();
    out.header = ws::frame_header(opcode, true, payload.size(), &mask);
    ws::mask_payload(payload.data(), payload.size(), mask, 0);
  } else {
    out.header = ws::frame_header(opcode, true, payload.size());
  }
  out.payload = std::move(payload);
  m_out.push_back(std::move(out));
  write_next();
}

void WsPeer::write_next() {
  if (m_writing || m_stream_ended) {
    return;
  }
  if (m_out.empty()) {
    if (m_finished) {
      m_stream_ended = true;
      m_stream->close();
    }
    return;
  }
  m_writing = true;
  const Outgoing& next = m_out.front();
  std::vector<asio::const_buffer> buffers{asio::buffer(next.header), asio::buffer(next.payload)};
  auto self = shared_from_this();
  m_stream->write(std::move(buffers), [self](const std::error_code& ec, std::size_t) {
    self->m_writing = false;
    if (ec) {
      self->m_out.clear();
      self->finish({ws::close_code::abnormal, ""}, "writing failed: " + ec.message());
      self->m_stream_ended = true;
      self->m_stream->close();
      return;
    }
    self->m_out.pop_front();
    self->write_next();
  });
}

void WsPeer::arm_close_timer() {
  m_close_timer.expires_after(
      std::chrono::milliseconds(static_cast<long long>(m_close_timeout * 1000.0)));
  std::weak_ptr<WsPeer> weak = shared_from_this();
  m_close_timer.async_wait([weak](const std::error_code& ec) {
    auto self = weak.lock();
    if (!ec && self && !self->m_finished) {
      self->m_out.clear();
      self->finish({ws::close_code::abnormal, ""},
                   "the other end did not finish the closing handshake");
    }
  });
}

void WsPeer::finish(const ws::Close& close, const std::string& error) {
  if (m_finished) {
    return;
  }
  m_finished = true;
  m_close_timer.cancel();
  end_stream_when_written();
  if (m_events.closed) {
    // Moved out first (it runs once); the other handlers stay: one of them may be running.
    auto closed = std::move(m_events.closed);
    m_events.closed = nullptr;
    closed(close, error);
  }
}

void WsPeer::end_stream_when_written() {
  if (!m_writing) {
    write_next();
  }
}

}  // namespace eq::serve
