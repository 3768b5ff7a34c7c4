#pragma once
// One open websocket connection (after its opening handshake), either end: the relay's side of
// a client's connection (Role::server: frames arrive masked, go out unmasked) or of its own
// connection to the upstream server (Role::client: the other way round), over a ByteStream (a
// TCP socket, or TLS over one). Everything runs on the io_context's one thread.
//
// Reading: frames are parsed as they arrive (websocket_frame.hpp) and a data message is
// assembled from its frames up to `max_message` bytes; pings are answered with pongs; a text
// message must be UTF-8 (else 1007). A data frame whose declared length would take its message
// past `max_message` is refused by its header, before its payload is read: events.too_big, then
// the closing handshake with 1009 (message too big), and every further byte of data from the
// peer is read and dropped (the payload of that frame too), never stored, until the peer's
// close frame arrives; so the peer, which is still sending, sees a clean close with 1009 however
// big the message (closing the socket under its feet instead would reset the connection and
// lose the close frame). Memory: the message being assembled (at most `max_message`), one read
// buffer, the queue of messages to send.
//
// Closing: close() sends a close frame, drops data messages that arrive after it, and ends the
// connection when the peer's close frame arrives, or after `close_timeout` seconds without a
// byte from the peer; a close frame from the peer is answered with one carrying its code. The
// socket is closed once the last frame queued has been written. events.closed is called exactly
// once, when the connection is over (the peer's close, or 1006 and the error when it ended
// without one); no event follows it.

#include <asio.hpp>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "eq/serve/websocket_frame.hpp"

namespace eq::serve {

// A connected byte stream. Handlers run on the stream's io_context.
class ByteStream {
 public:
  using Handler = std::function<void(const std::error_code&, std::size_t)>;
  virtual ~ByteStream() = default;
  virtual void read_some(asio::mutable_buffer buffer, Handler handler) = 0;
  // Writes all of the buffers (which must stay valid until the handler runs).
  virtual void write(std::vector<asio::const_buffer> buffers, Handler handler) = 0;
  // Ends the connection (shuts the socket down and closes it); idempotent.
  virtual void close() = 0;
  // "ADDRESS:PORT" of the other end.
  virtual std::string remote() const = 0;
};

std::unique_ptr<ByteStream> make_tcp_stream(asio::ip::tcp::socket socket);

struct WsEvents {
  std::function<void(ws::Opcode opcode, std::string payload)> message;
  std::function<void(std::uint64_t size)> too_big;
  std::function<void(const ws::Close& close, const std::string& error)> closed;
};

class WsPeer : public std::enable_shared_from_this<WsPeer> {
 public:
  enum class Role { server, client };

  WsPeer(asio::io_context& io, std::unique_ptr<ByteStream> stream, Role role,
         std::size_t max_message, double close_timeout);
  ~WsPeer();
  WsPeer(const WsPeer&) = delete;
  WsPeer& operator=(const WsPeer&) = delete;

  // Starts reading; `already_read` are bytes that came with the handshake.
  void start(WsEvents events, std::string already_read = {});
  // Queues a message; ignored once a close frame was sent.
  void send(ws::Opcode opcode, std::string payload);
  // The closing handshake (once); code 1005 sends a close frame without a code.
  void close(std::uint16_t code, const std::string& reason);
  // Ends the connection at once, without a close frame (events.closed gets 1006 and `why`).
  void abort(const std::string& why);

  // Neither end has sent a close frame.
  bool is_open() const { return !m_close_sent && !m_close_received && !m_finished; }
  const std::string& remote() const { return m_remote; }

 private:
  struct Outgoing {
    std::string header;
    std::string payload;
  };

  void read_more();
  void on_read(const std::error_code& ec, std::size_t n);
  // Consumes frames from data[0, size); returns how many bytes it used.
  std::size_t process(const char* data, std::size_t size);
  void begin_frame(const ws::FrameHeader& header);
  void control_frame(ws::Opcode opcode, std::string payload);
  void finish_message();
  void protocol_failure(std::uint16_t code, const std::string& message);
  void queue(ws::Opcode opcode, std::string payload);
  void write_next();
  void arm_close_timer();
  void finish(const ws::Close& close, const std::string& error);
  void end_stream_when_written();

  asio::io_context& m_io;
  std::unique_ptr<ByteStream> m_stream;
  Role m_role;
  std::size_t m_max_message;
  double m_close_timeout;
  std::string m_remote;
  WsEvents m_events;

  std::string m_in;  // bytes read and not consumed (part of a header or of a control frame)
  std::vector<char> m_chunk;  // the read buffer
  std::optional<ws::FrameHeader> m_frame;
  std::uint64_t m_frame_done = 0;            // payload bytes of m_frame consumed
  std::optional<ws::Opcode> m_message_type;  // the data message under way
  std::string m_message;
  bool m_dropping = false;  // the message under way is dropped (too big, or after close())

  std::deque<Outgoing> m_out;
  bool m_writing = false;
  bool m_close_sent = false;
  bool m_close_received = false;
  bool m_finished = false;
  bool m_stream_ended = false;
  bool m_reading = false;
  asio::steady_timer m_close_timer;
};

}  // namespace eq::serve
