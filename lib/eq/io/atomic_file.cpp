#include "eq/io/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "eq/error.hpp"

namespace eq::io {
namespace {

// The umask, read without changing it (umask(2) can only set it); 022 when unknown.
mode_t current_umask() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("Umask:", 0) == 0) {
      return static_cast<mode_t>(std::strtoul(line.c_str() + 6, nullptr, 8));
    }
  }
  return 022;
}

std::string failure(const std::string& action, const std::string& path) {
  return action + " " + quote(path) + " failed: " + std::strerror(errno);
}

}  // namespace

AtomicFile::AtomicFile(const std::string& path, bool overwrite, bool sync)
    : m_path(path), m_overwrite(overwrite), m_sync(sync) {
  struct stat target;
  const bool exists = ::stat(path.c_str(), &target) == 0;
  if (exists && !overwrite) {
    throw Error(quote(path) + " exists already; not overwriting it");
  }
  const std::filesystem::path p(path);
  std::filesystem::path folder = p.parent_path();
  if (folder.empty()) {
    folder = ".";
  }
  m_temporary_path = (folder / ("." + p.filename().string() + ".tmp.XXXXXX")).string();
  m_fd = ::mkstemp(m_temporary_path.data());
  if (m_fd < 0) {
    throw Error(failure("creating a temporary file for", path));
  }
  // Read once: a batch commits thousands of files, and nothing here changes the umask.
  static const mode_t umask = current_umask();
  const mode_t mode = exists ? (target.st_mode & 07777) : (0666 & ~umask);
  ::fchmod(m_fd, mode);
}

AtomicFile::~AtomicFile() {
  if (m_fd >= 0) {
    ::close(m_fd);
  }
  if (!m_committed) {
    ::unlink(m_temporary_path.c_str());
  }
}

void AtomicFile::write(std::string_view data) {
  if (m_fd < 0) {
    throw Error("writing " + quote(m_path) + " after it was committed");
  }
  while (!data.empty()) {
    const ssize_t n = ::write(m_fd, data.data(), data.size());
    if (n < 0) {
      if (errno == EINTR) {
        continue;
      }
      throw Error(failure("writing", m_path));
    }
    data.remove_prefix(static_cast<std::size_t>(n));
  }
}

void AtomicFile::commit() {
  if (m_fd < 0) {
    throw Error(quote(m_path) + " was committed already");
  }
  if (m_sync && ::fsync(m_fd) != 0) {
    throw Error(failure("writing", m_path));
  }
  const int fd = m_fd;
  m_fd = -1;
  if (::close(fd) != 0) {
    throw Error(failure("writing", m_path));
  }
  if (m_overwrite) {
    if (::rename(m_temporary_path.c_str(), m_path.c_str()) != 0) {
      throw Error(failure("renaming the temporary file to", m_path));
    }
  } else if (::renameat2(AT_FDCWD, m_temporary_path.c_str(), AT_FDCWD, m_path.c_str(),
                         RENAME_NOREPLACE) != 0) {
    if (errno == EEXIST) {
      throw Error(quote(m_path) + " exists already; not overwriting it");
    }
    // File systems without RENAME_NOREPLACE: link(2) fails as well when the target exists.
    if (errno != EINVAL && errno != ENOSYS) {
      throw Error(failure("renaming the temporary file to", m_path));
    }
    if (::link(m_temporary_path.c_str(), m_path.c_str()) != 0) {
      if (errno == EEXIST) {
        throw Error(quote(m_path) + " exists already; not overwriting it");
      }
      throw Error(failure("renaming the temporary file to", m_path));
    }
    ::unlink(m_temporary_path.c_str());
  }
  m_committed = true;
}

}  // namespace eq::io
