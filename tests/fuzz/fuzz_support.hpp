#pragma once
// Helpers shared by the libFuzzer targets of tests/fuzz.
//
// Each target feeds one input to one library entry point the way the tools call it, and lets
// only eq::Error (a clean refusal: one message, exit status 2 in a tool) pass. Anything else
// (another exception, a crash, a sanitizer report, a leak, a hang) is a finding. The limits
// are smaller than the tools' defaults so that a run explores instead of allocating: a frame
// of at most 2^20 pixels and 2^24 encoded bytes.

#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "eq/io/frame.hpp"

namespace eq::fuzz {

inline io::Limits small_limits() {
  io::Limits limits;
  limits.max_pixels = std::uint64_t(1) << 20;
  limits.max_encoded_bytes = std::uint64_t(1) << 24;
  return limits;
}

// An in-memory file holding `data`, named by a path that open(2) accepts, so that the readers
// that take a path (FrameReader, JsonLinesReader) read it exactly as they read a file.
class MemoryFile {
 public:
  MemoryFile(const std::uint8_t* data, std::size_t size) : m_fd(memfd_create("eq-fuzz", 0)) {
    if (m_fd < 0) {
      std::perror("memfd_create");
      std::abort();
    }
    for (std::size_t done = 0; done < size;) {
      const ssize_t n = ::write(m_fd, data + done, size - done);
      if (n <= 0) {
        std::perror("write");
        std::abort();
      }
      done += static_cast<std::size_t>(n);
    }
    m_path = "/proc/self/fd/" + std::to_string(m_fd);
  }
  ~MemoryFile() { ::close(m_fd); }
  MemoryFile(const MemoryFile&) = delete;
  MemoryFile& operator=(const MemoryFile&) = delete;

  const std::string& path() const { return m_path; }

 private:
  int m_fd;
  std::string m_path;
};

// Stops the run with a message: an invariant the library promises does not hold.
[[noreturn]] inline void broken(const char* what) {
  std::fprintf(stderr, "eq-fuzz: invariant broken: %s\n", what);
  std::abort();
}

}  // namespace eq::fuzz
