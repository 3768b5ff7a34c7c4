#include "eq/process/stream_process.hpp"

#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <sstream>

#include "eq/error.hpp"

namespace eq::process {
namespace {

bool blank(const std::string& line) {
  return line.find_first_not_of(" \t\r") == std::string::npos;
}

std::string trimmed(const std::string& line) {
  const auto begin = line.find_first_not_of(" \t\r");
  if (begin == std::string::npos)
    return "";
  return line.substr(begin, line.find_last_not_of(" \t\r") - begin + 1);
}

std::string seconds_text(double seconds) {
  std::ostringstream out;
  out << seconds;
  return out.str();
}

}  // namespace

StreamProcess::StreamProcess(const std::vector<std::string>& argv, StreamOptions options,
                             std::string who)
    : m_argv(argv), m_options(std::move(options)), m_who(std::move(who)) {
  const ChildPipes child = start_child(m_argv, m_options.environment, true);
  m_pid = child.pid;
  m_in = child.in;
  m_out = child.out;
  m_err = child.err;
}

StreamProcess::~StreamProcess() {
  kill_group();
  close_fd(m_in);
  close_fd(m_out);
  close_fd(m_err);
}

void StreamProcess::close_fd(int& fd) {
  if (fd >= 0)
    ::close(fd);
  fd = -1;
}

void StreamProcess::kill_group() {
  if (m_pid < 0 || m_reaped)
    return;
  kill(-m_pid, SIGKILL);
  kill(m_pid, SIGKILL);  // in case it left the group
  while (waitpid(m_pid, &m_status, 0) < 0 && errno == EINTR) {
  }
  m_reaped = true;
}

bool StreamProcess::exited() {
  if (!m_reaped && m_pid >= 0 && waitpid(m_pid, &m_status, WNOHANG) == m_pid)
    m_reaped = true;
  return m_reaped;
}

bool StreamProcess::wait_exit(Clock::time_point deadline) {
  while (!exited()) {
    if (Clock::now() >= deadline)
      return false;
    wait(std::min(deadline, Clock::now() + std::chrono::milliseconds(10)), false);
  }
  return true;
}

std::string StreamProcess::how_it_ended() const {
  ProcessResult result;
  if (WIFSIGNALED(m_status)) {
    result.end = ProcessResult::End::signalled;
    result.code = WTERMSIG(m_status);
  } else {
    result.code = WEXITSTATUS(m_status);
  }
  return result.describe(ProcessOptions{});
}

std::string StreamProcess::first_error_line() const {
  ProcessResult result;
  result.error = m_error;
  return result.first_error_line();
}

void StreamProcess::fail(const std::string& what) {
  if (m_err >= 0) {  // what the child said before it went
    bool overflow = false;
    if (!drain_available(m_err, m_error, m_options.max_error, overflow))
      close_fd(m_err);
  }
  m_failed = true;
  kill_group();
  throw Error(what + stderr_says(first_error_line()));
}

short StreamProcess::wait(Clock::time_point deadline, bool want_write) {
  pollfd fds[3];
  nfds_t count = 0;
  if (want_write && m_in >= 0)
    fds[count++] = {m_in, POLLOUT, 0};
  if (m_out >= 0)
    fds[count++] = {m_out, POLLIN, 0};
  if (m_err >= 0)
    fds[count++] = {m_err, POLLIN, 0};
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
      deadline - Clock::now() + std::chrono::microseconds(999));
  const int wait_ms = static_cast<int>(std::clamp<long long>(left.count(), 0, 1000));
  if (count == 0) {  // only the exit is awaited
    if (wait_ms > 0)
      usleep(static_cast<useconds_t>(std::min(wait_ms, 10)) * 1000);
    return 0;
  }
  if (poll(fds, count, wait_ms) < 0 && errno != EINTR)
    throw Error(std::string("poll failed: ") + std::strerror(errno));
  short in_events = 0;
  for (nfds_t i = 0; i < count; ++i) {
    if (fds[i].revents == 0)
      continue;
    bool overflow = false;
    if (fds[i].fd == m_in) {
      in_events = fds[i].revents;
    } else if (fds[i].fd == m_out) {
      // Room for one whole answer and the start of the next line: more is trouble anyway.
      if (!drain_available(m_out, m_pending, m_options.max_line + 2, overflow))
        close_fd(m_out);
      if (overflow)
        fail(m_who + " printed more than " + std::to_string(m_options.max_line) +
             " bytes on standard output without a newline or beyond its answer" +
             (m_last_context.empty() ? "" : " (after " + m_last_context + ")"));
    } else if (fds[i].fd == m_err) {
      if (!drain_available(m_err, m_error, m_options.max_error, overflow))
        close_fd(m_err);
    }
  }
  return in_events;
}

bool StreamProcess::take_line(std::string& line) {
  for (;;) {
    const auto end = m_pending.find('\n');
    if (end == std::string::npos)
      return false;
    line = m_pending.substr(0, end);
    m_pending.erase(0, end + 1);
    if (!blank(line)) {
      line = trimmed(line);
      return true;
    }
  }
}

std::string StreamProcess::exchange(const std::string& input, const std::string& context) {
  if (m_failed)
    throw Error(m_who + " cannot be given " + context + ": it was stopped after an error");
  IgnoreSigpipe ignore_sigpipe;
  const std::string after =
      m_last_context.empty() ? "" : " (a second line for " + m_last_context + "?)";
  // Anything on stdout now came before this input was written.
  wait(Clock::now(), false);
  std::string line;
  if (take_line(line))
    fail(m_who + " printed " + excerpt(line) + " before it was given " + context + after);
  if (m_out < 0) {
    if (!blank(m_pending))
      fail(m_who + " printed " + excerpt(m_pending) + " before it was given " + context + after);
    fail(m_who + (exited() ? " " + how_it_ended() : " closed its standard output") +
         " before it was given " + context);
  }
  ++m_exchanges;
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(
                         std::chrono::duration<double>(m_options.timeout_seconds));
  std::size_t written = 0;
  bool stopped_reading = false;
  for (;;) {
    if (written < input.size() && m_in >= 0) {
      const ssize_t n = ::write(m_in, input.data() + written, input.size() - written);
      if (n > 0) {
        written += static_cast<std::size_t>(n);
      } else if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
        close_fd(m_in);  // EPIPE: it does not read any more
        stopped_reading = true;
      }
    }
    const std::string unread = stopped_reading ? " (it stopped reading its standard input after " +
                                                     std::to_string(written) + " of " +
                                                     std::to_string(input.size()) + " bytes)"
                                               : "";
    if (take_line(line)) {
      if (written < input.size()) {
        fail(m_who + " answered " + excerpt(line) + " on " + context + " before it read all of it" +
             (stopped_reading ? unread
                              : " (" + std::to_string(written) + " of " +
                                    std::to_string(input.size()) + " bytes)"));
      }
      std::string second;
      if (take_line(second)) {
        fail(m_who + " printed two lines for " + context + ": " + excerpt(line) + ", then " +
             excerpt(second));
      }
      m_last_context = context;
      return line;
    }
    if (m_out < 0) {  // stdout is closed: it is ending, or has ended
      wait_exit(deadline);
      const std::string partial =
          blank(m_pending) ? "" : " (it printed " + excerpt(m_pending) + " without a newline)";
      fail(m_who + " " + (m_reaped ? how_it_ended() : "closed its standard output") + " on " +
           context + " before it answered" + unread + partial);
    }
    if (Clock::now() >= deadline) {
      kill_group();
      fail(m_who + " timed out after " + seconds_text(m_options.timeout_seconds) + " s on " +
           context + unread + "; its process group was killed");
    }
    wait(deadline, written < input.size() && m_in >= 0);
  }
}

void StreamProcess::finish() {
  if (m_failed)
    throw Error(m_who + " cannot be finished: it was stopped after an error");
  IgnoreSigpipe ignore_sigpipe;
  close_fd(m_in);
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(
                         std::chrono::duration<double>(m_options.timeout_seconds));
  const std::string after = m_last_context.empty()
                                ? " before it was given anything"
                                : " after its answer for " + m_last_context + ", the last input";
  std::string line;
  while (m_out >= 0 && Clock::now() < deadline) {
    wait(deadline, false);
    if (take_line(line))
      fail(m_who + " printed " + excerpt(line) + after + " (more lines than inputs)");
  }
  if (m_out < 0 && !blank(m_pending))
    fail(m_who + " printed " + excerpt(m_pending) + after + " (more lines than inputs)");
  const std::string inputs =
      std::to_string(m_exchanges) + (m_exchanges == 1 ? " input" : " inputs");
  if (m_out >= 0 || !wait_exit(deadline)) {
    kill_group();
    fail(m_who + " did not exit within " + seconds_text(m_options.timeout_seconds) +
         " s of the end of its input (after " + inputs + "); its process group was killed");
  }
  if (!WIFEXITED(m_status) || WEXITSTATUS(m_status) != 0)
    fail(m_who + " " + how_it_ended() + " at the end of its input (after " + inputs + ")");
  close_fd(m_out);
  close_fd(m_err);
}

}  // namespace eq::process
