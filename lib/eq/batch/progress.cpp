#include "eq/batch/progress.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>

#include "eq/diagnostics.hpp"

namespace eq::batch {
namespace {

using Clock = std::chrono::steady_clock;

std::string clock_time(double seconds) {
  const long s = std::lround(seconds);
  char text[32];
  if (s >= 3600) {
    std::snprintf(text, sizeof text, "%ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
  } else {
    std::snprintf(text, sizeof text, "%ld:%02ld", s / 60, s % 60);
  }
  return text;
}

}  // namespace

Progress::Progress(bool enabled, std::optional<long> total)
    : m_enabled(enabled && ::isatty(STDERR_FILENO) == 1),
      m_total(total),
      m_start(Clock::now()),
      m_last_draw(m_start) {}

Progress::~Progress() {
  finish();
}

std::string Progress::line(long done, std::optional<long> total, double seconds) {
  const double rate = seconds > 0 ? static_cast<double>(done) / seconds : 0.0;
  std::string text = program_name() + ": " + std::to_string(done);
  if (total)
    text += "/" + std::to_string(*total);
  char figures[64];
  std::snprintf(figures, sizeof figures, " frames, %.0f frames/s", rate);
  text += figures;
  if (total && rate > 0 && done <= *total)
    text += ", ETA " + clock_time(static_cast<double>(*total - done) / rate);
  return text;
}

void Progress::draw() {
  const double seconds = std::chrono::duration<double>(Clock::now() - m_start).count();
  // "\033[K" clears what a longer earlier line left behind.
  std::fprintf(stderr, "\r%s\033[K", line(m_done, m_total, seconds).c_str());
  std::fflush(stderr);
}

void Progress::advance() {
  ++m_done;
  if (!m_enabled)
    return;
  // Nothing for runs shorter than a second (a one-frame pipeline), then four times a second.
  const auto now = Clock::now();
  if (now - m_start >= std::chrono::seconds(1) &&
      (!m_drawn || now - m_last_draw >= std::chrono::milliseconds(250))) {
    m_drawn = true;
    m_last_draw = now;
    draw();
  }
}

void Progress::finish() {
  if (!m_enabled || m_finished || !m_drawn)
    return;
  m_finished = true;
  draw();
  std::fputc('\n', stderr);
}

std::optional<long> count_lines(const std::string& path) {
  if (path == "-")
    return std::nullopt;
  struct stat info;
  if (::stat(path.c_str(), &info) != 0 || !S_ISREG(info.st_mode))
    return std::nullopt;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0)
    return std::nullopt;
  long lines = 0;
  bool blank = true;  // the line so far holds only white space
  char buffer[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n <= 0) {
      ::close(fd);
      if (n < 0)
        return std::nullopt;
      break;
    }
    for (ssize_t i = 0; i < n; ++i) {
      const char c = buffer[i];
      if (c == '\n') {
        lines += blank ? 0 : 1;
        blank = true;
      } else if (c != ' ' && c != '\t' && c != '\r') {
        blank = false;
      }
    }
  }
  return lines + (blank ? 0 : 1);
}

}  // namespace eq::batch
