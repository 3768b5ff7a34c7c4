#pragma once
// Bytes in memory and bytes from a file descriptor, for the codecs and the frame reader.
//
// ByteBuffer is a growable buffer whose new bytes are left uninitialised (a std::vector would
// zero every byte of every frame first); it keeps its capacity across clear(), so a stream of
// frames allocates once. ByteInput reads a file descriptor through a buffer with read(2) and
// never waits for more bytes than its caller asked for (read(2) hands over what is there), so a
// filter in an interactive pipeline is never blocked waiting for a frame that is not yet sent.
// Every read asks only for bytes the caller needs now: the bytes a read(2) returns beyond them
// are those that were already there, so a reader never waits on input past the frame or line
// it is reading (man eq(7), CLOSED LOOP).
// MemorySource and ByteInput offer the same get/peek/read interface, so one netpbm parser
// (netpbm.hpp) serves memory and streams. None of these is thread-safe.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

namespace eq::io {

using ByteSpan = std::span<const unsigned char>;

class ByteBuffer {
 public:
  unsigned char* data() { return m_data.get(); }
  const unsigned char* data() const { return m_data.get(); }
  std::size_t size() const { return m_size; }
  ByteSpan span() const { return {m_data.get(), m_size}; }
  void clear() { m_size = 0; }
  // Appends `count` uninitialised bytes and returns where they start.
  unsigned char* grow(std::size_t count);
  // Drops the bytes past `size` (size <= size()).
  void truncate(std::size_t size) { m_size = size; }
  // Makes room for `capacity` bytes in total without changing size().
  void reserve(std::size_t capacity);

 private:
  std::unique_ptr<unsigned char[]> m_data;
  std::size_t m_size = 0;
  std::size_t m_capacity = 0;
};

// Reads bytes from memory; get() and peek() return -1 at the end.
class MemorySource {
 public:
  explicit MemorySource(ByteSpan bytes) : m_bytes(bytes) {}
  int get() { return m_position < m_bytes.size() ? m_bytes[m_position++] : -1; }
  int peek() const { return m_position < m_bytes.size() ? m_bytes[m_position] : -1; }
  // Copies up to `count` bytes; fewer only at the end.
  std::size_t read(unsigned char* target, std::size_t count);
  std::size_t position() const { return m_position; }

 private:
  ByteSpan m_bytes;
  std::size_t m_position = 0;
};

class ByteInput {
 public:
  static constexpr std::size_t kBufferBytes = std::size_t(1) << 16;

  // Reads `fd`, closing it at the end when `owns_fd`. `name` is used in messages ("'x.png'").
  ByteInput(int fd, bool owns_fd, std::string name);
  // Opens `path` for reading, "-" meaning standard input; throws eq::Error naming the file.
  // open(2) of a FIFO waits for its writer; with `wait_for_writer` false it does not, and a
  // read before any writer has opened it is the end of the input (for a reader that reads
  // only after the writer has written, as eq-uncanon reads eq-canon's records).
  static std::unique_ptr<ByteInput> open(const std::string& path, bool wait_for_writer = true);
  ~ByteInput();
  ByteInput(const ByteInput&) = delete;
  ByteInput& operator=(const ByteInput&) = delete;

  const std::string& name() const { return m_name; }

  // The buffered bytes not yet consumed.
  const unsigned char* data() const { return m_buffer.get() + m_begin; }
  std::size_t available() const { return m_end - m_begin; }
  // Reads until at least `count` bytes are buffered or the input ends; returns available().
  std::size_t want(std::size_t count);
  // True when a read would not block: bytes are buffered, the input has ended, or poll(2) says
  // the descriptor has bytes (or its writer has gone). Never reads, never waits.
  bool ready();
  // Reads what the descriptor holds now, without waiting (only when ready() says a read would
  // not block); returns the number of bytes added, 0 when it would block or the input ended.
  std::size_t read_ready();
  // True once a read has returned the end of the input.
  bool ended() const { return m_at_end; }
  // Makes interrupt() work: from then on every wait for input also watches a pipe of its own
  // (one poll(2) more per read). Call before other threads may call interrupt().
  void allow_interrupt();
  // Ends a wait for input, now or the next one, on any thread: the reading call throws
  // eq::Error. For a reader that must stop when another thread has failed (a closed loop's
  // next frame may never come). Does nothing unless allow_interrupt() was called.
  void interrupt();
  void consume(std::size_t count) { m_begin += count; }

  int get() { return m_begin < m_end || refill() ? m_buffer[m_begin++] : -1; }
  int peek() { return m_begin < m_end || refill() ? m_buffer[m_begin] : -1; }
  // Copies up to `count` bytes (large reads go straight from read(2) to `target`); fewer only
  // at the end of the input.
  std::size_t read(unsigned char* target, std::size_t count);
  // Appends everything up to the end of the input to `out`. Throws eq::Error, naming `what`,
  // when `out` would grow beyond `max_bytes`.
  void read_to_end(ByteBuffer& out, std::uint64_t max_bytes, const std::string& what);

 private:
  // One read(2) into the free part of the buffer; false at the end of the input.
  bool refill();
  // One read(2) of at most `count` bytes; 0 at the end. Throws eq::Error on failure.
  std::size_t read_some(unsigned char* target, std::size_t count);

  int m_fd;
  int m_wake[2] = {-1, -1};  // allow_interrupt's pipe
  bool m_owns_fd;
  bool m_at_end = false;
  std::string m_name;
  std::unique_ptr<unsigned char[]> m_buffer;
  std::size_t m_capacity = kBufferBytes;
  std::size_t m_begin = 0;
  std::size_t m_end = 0;
};

// The first `count` bytes as lowercase hex pairs separated by spaces ("3c 68 74 6d").
std::string hex_bytes(ByteSpan bytes, std::size_t count = 4);

inline std::uint32_t load_be32(const unsigned char* p) {
  return std::uint32_t(p[0]) << 24 | std::uint32_t(p[1]) << 16 | std::uint32_t(p[2]) << 8 | p[3];
}
inline std::uint32_t load_le32(const unsigned char* p) {
  return std::uint32_t(p[3]) << 24 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[1]) << 8 | p[0];
}
inline std::uint16_t load_le16(const unsigned char* p) {
  return std::uint16_t(p[1] << 8 | p[0]);
}
inline std::uint16_t load_be16(const unsigned char* p) {
  return std::uint16_t(p[0] << 8 | p[1]);
}

// Swaps the bytes of `count` 16-bit (or 32-bit) values from `source` to `target` (which may be
// the same memory).
void swap_bytes16(const void* source, void* target, std::size_t count);
void swap_bytes32(const void* source, void* target, std::size_t count);

}  // namespace eq::io
