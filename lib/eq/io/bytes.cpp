#include "eq/io/bytes.hpp"

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "eq/error.hpp"

namespace eq::io {

unsigned char* ByteBuffer::grow(std::size_t count) {
  if (count > m_capacity - m_size) {
    reserve(std::max(m_size + count, 2 * m_capacity));
  }
  unsigned char* start = m_data.get() + m_size;
  m_size += count;
  return start;
}

void ByteBuffer::reserve(std::size_t capacity) {
  if (capacity <= m_capacity) {
    return;
  }
  capacity = std::max<std::size_t>(capacity, 4096);
  auto data = std::make_unique_for_overwrite<unsigned char[]>(capacity);
  if (m_size > 0) {
    std::memcpy(data.get(), m_data.get(), m_size);
  }
  m_data = std::move(data);
  m_capacity = capacity;
}

std::size_t MemorySource::read(unsigned char* target, std::size_t count) {
  const std::size_t n = std::min(count, m_bytes.size() - m_position);
  if (n > 0) {
    std::memcpy(target, m_bytes.data() + m_position, n);
  }
  m_position += n;
  return n;
}

ByteInput::ByteInput(int fd, bool owns_fd, std::string name)
    : m_fd(fd),
      m_owns_fd(owns_fd),
      m_name(std::move(name)),
      m_buffer(std::make_unique_for_overwrite<unsigned char[]>(kBufferBytes)) {}

std::unique_ptr<ByteInput> ByteInput::open(const std::string& path, bool wait_for_writer) {
  if (path == "-") {
    return std::make_unique<ByteInput>(STDIN_FILENO, false, "standard input");
  }
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | (wait_for_writer ? 0 : O_NONBLOCK));
  if (fd < 0) {
    throw Error("cannot open " + quote(path) + ": " + std::strerror(errno));
  }
  if (!wait_for_writer) {
    ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);  // reads wait again
  }
  return std::make_unique<ByteInput>(fd, true, quote(path));
}

ByteInput::~ByteInput() {
  if (m_owns_fd) {
    ::close(m_fd);
  }
  if (m_wake[0] >= 0) {
    ::close(m_wake[0]);
    ::close(m_wake[1]);
  }
}

void ByteInput::allow_interrupt() {
  if (m_wake[0] < 0 && ::pipe2(m_wake, O_CLOEXEC | O_NONBLOCK) != 0) {
    throw Error(std::string("cannot make a pipe: ") + std::strerror(errno));
  }
}

void ByteInput::interrupt() {
  if (m_wake[1] >= 0) {
    const char byte = 1;
    [[maybe_unused]] const ssize_t ignored = ::write(m_wake[1], &byte, 1);
  }
}

std::size_t ByteInput::read_some(unsigned char* target, std::size_t count) {
  if (m_at_end) {
    return 0;
  }
  if (m_wake[0] >= 0) {
    // Wait for input or for interrupt(), whichever comes first.
    pollfd waits[2] = {{m_fd, POLLIN, 0}, {m_wake[0], POLLIN, 0}};
    for (;;) {
      const int n = ::poll(waits, 2, -1);
      if (n < 0 && errno == EINTR) {
        continue;
      }
      if (n < 0) {
        throw Error("waiting for " + m_name + " failed: " + std::strerror(errno));
      }
      if (waits[1].revents != 0) {
        throw Error("reading " + m_name + " was stopped");
      }
      break;
    }
  }
  for (;;) {
    const ssize_t n = ::read(m_fd, target, count);
    if (n > 0) {
      return static_cast<std::size_t>(n);
    }
    if (n == 0) {
      m_at_end = true;
      return 0;
    }
    if (errno != EINTR) {
      throw Error("reading " + m_name + " failed: " + std::strerror(errno));
    }
  }
}

bool ByteInput::refill() {
  if (m_begin == m_end) {
    m_begin = m_end = 0;
  }
  if (m_end == m_capacity) {
    std::memmove(m_buffer.get(), m_buffer.get() + m_begin, m_end - m_begin);
    m_end -= m_begin;
    m_begin = 0;
    if (m_end == m_capacity) {
      return true;
    }
  }
  const std::size_t n = read_some(m_buffer.get() + m_end, m_capacity - m_end);
  m_end += n;
  return n > 0;
}

std::size_t ByteInput::want(std::size_t count) {
  if (count > m_capacity) {
    auto bigger = std::make_unique_for_overwrite<unsigned char[]>(count);
    std::memcpy(bigger.get(), m_buffer.get() + m_begin, m_end - m_begin);
    m_buffer = std::move(bigger);
    m_end -= m_begin;
    m_begin = 0;
    m_capacity = count;
  }
  if (m_capacity - m_begin < count) {
    std::memmove(m_buffer.get(), m_buffer.get() + m_begin, m_end - m_begin);
    m_end -= m_begin;
    m_begin = 0;
  }
  while (available() < count && refill()) {
  }
  return available();
}

bool ByteInput::ready() {
  if (available() > 0 || m_at_end) {
    return true;
  }
  pollfd descriptor{m_fd, POLLIN, 0};
  for (;;) {
    const int n = ::poll(&descriptor, 1, 0);
    if (n >= 0) {
      return n > 0;
    }
    if (errno != EINTR) {
      throw Error("waiting for " + m_name + " failed: " + std::strerror(errno));
    }
  }
}

std::size_t ByteInput::read_ready() {
  if (m_at_end) {
    return 0;
  }
  if (m_end == m_capacity && m_begin == 0) {
    return 0;  // the buffer is full: the caller has bytes to look at first
  }
  pollfd descriptor{m_fd, POLLIN, 0};
  if (::poll(&descriptor, 1, 0) <= 0) {
    return 0;
  }
  const std::size_t before = available();
  refill();
  return available() - before;
}

std::size_t ByteInput::read(unsigned char* target, std::size_t count) {
  std::size_t done = std::min(count, available());
  if (done > 0) {
    std::memcpy(target, data(), done);
  }
  m_begin += done;
  while (done < count) {
    const std::size_t rest = count - done;
    if (rest >= m_capacity / 2) {
      const std::size_t n = read_some(target + done, rest);
      if (n == 0) {
        break;
      }
      done += n;
      continue;
    }
    if (!refill()) {
      break;
    }
    const std::size_t n = std::min(rest, available());
    std::memcpy(target + done, data(), n);
    m_begin += n;
    done += n;
  }
  return done;
}

void ByteInput::read_to_end(ByteBuffer& out, std::uint64_t max_bytes, const std::string& what) {
  const auto check = [&](std::size_t size) {
    if (size > max_bytes) {
      throw Error(what + " is longer than the limit of " + std::to_string(max_bytes) + " bytes");
    }
  };
  check(out.size() + available());
  if (available() > 0) {
    std::memcpy(out.grow(available()), data(), available());
  }
  m_begin = m_end = 0;
  for (;;) {
    const std::size_t room = kBufferBytes;
    unsigned char* target = out.grow(room);
    const std::size_t n = read_some(target, room);
    out.truncate(out.size() - room + n);
    if (n == 0) {
      return;
    }
    check(out.size());
  }
}

std::string hex_bytes(ByteSpan bytes, std::size_t count) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string text;
  for (std::size_t i = 0; i < std::min(count, bytes.size()); ++i) {
    if (i > 0) {
      text += ' ';
    }
    text += kDigits[bytes[i] >> 4];
    text += kDigits[bytes[i] & 15];
  }
  return text;
}

// Eight bytes at a time with shifts and masks: no byte-wise loop, and the compiler is free to
// vectorise it.
void swap_bytes16(const void* source, void* target, std::size_t count) {
  const auto* s = static_cast<const unsigned char*>(source);
  auto* t = static_cast<unsigned char*>(target);
  std::size_t i = 0;
  for (; i + 4 <= count; i += 4) {
    std::uint64_t v;
    std::memcpy(&v, s + 2 * i, 8);
    v = (v & 0x00ff00ff00ff00ffull) << 8 | (v >> 8 & 0x00ff00ff00ff00ffull);
    std::memcpy(t + 2 * i, &v, 8);
  }
  for (; i < count; ++i) {
    const unsigned char a = s[2 * i];
    t[2 * i] = s[2 * i + 1];
    t[2 * i + 1] = a;
  }
}

void swap_bytes32(const void* source, void* target, std::size_t count) {
  const auto* s = static_cast<const unsigned char*>(source);
  auto* t = static_cast<unsigned char*>(target);
  for (std::size_t i = 0; i < count; ++i) {
    std::uint32_t v;
    std::memcpy(&v, s + 4 * i, 4);
    v = __builtin_bswap32(v);
    std::memcpy(t + 4 * i, &v, 4);
  }
}

}  // namespace eq::io
