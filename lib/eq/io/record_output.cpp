#include "eq/io/record_output.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "eq/error.hpp"

namespace eq::io {

bool is_stream_path(const std::string& path) {
  struct stat info;
  return ::stat(path.c_str(), &info) == 0 && !S_ISREG(info.st_mode) && !S_ISDIR(info.st_mode);
}

RecordOutput::RecordOutput(const std::string& path, std::string what)
    : m_path(path), m_what(std::move(what)) {
  if (!is_stream_path(path)) {
    m_file.emplace(path);
    return;
  }
  for (;;) {
    // A FIFO's open waits for its reader: the records in a FIFO live only while one of its
    // ends is open, so a writer that finished before its reader came would lose them.
    m_fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC | O_NOCTTY);
    if (m_fd >= 0 || errno != EINTR)
      break;
  }
  if (m_fd < 0) {
    throw Error("cannot open " + quote(path) + " for " + m_what + ": " + std::strerror(errno));
  }
}

RecordOutput::~RecordOutput() {
  if (m_fd >= 0)
    ::close(m_fd);
}

void RecordOutput::write(std::string_view lines) {
  if (m_file) {
    m_file->write(lines);
    return;
  }
  std::size_t done = 0;
  while (done < lines.size()) {
    const ssize_t n = ::write(m_fd, lines.data() + done, lines.size() - done);
    if (n < 0 && errno == EINTR)
      continue;
    if (n <= 0) {
      throw Error("writing " + m_what + " to " + quote(m_path) +
                  " failed: " + std::strerror(n < 0 ? errno : EIO));
    }
    done += static_cast<std::size_t>(n);
  }
}

void RecordOutput::commit() {
  if (m_file) {
    m_file->commit();
    return;
  }
  const int fd = m_fd;
  m_fd = -1;
  if (::close(fd) != 0 && errno != EINTR) {
    throw Error("closing " + quote(m_path) + " failed: " + std::strerror(errno));
  }
}

}  // namespace eq::io
