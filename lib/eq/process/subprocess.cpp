#include "eq/process/subprocess.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <sstream>

#include "eq/error.hpp"

extern char** environ;

namespace eq::process {
namespace {

using Clock = std::chrono::steady_clock;

class Fd {
 public:
  Fd() = default;
  explicit Fd(int fd) : m_fd(fd) {}
  ~Fd() { close(); }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return m_fd; }
  bool open() const { return m_fd >= 0; }
  void close() {
    if (m_fd >= 0)
      ::close(m_fd);
    m_fd = -1;
  }
  void reset(int fd) {
    close();
    m_fd = fd;
  }
  int release() {
    const int fd = m_fd;
    m_fd = -1;
    return fd;
  }

 private:
  int m_fd = -1;
};

struct Pipe {
  Fd read;
  Fd write;
};

void make_pipe(Pipe& p) {
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) {
    throw Error(std::string("cannot create a pipe: ") + std::strerror(errno));
  }
  p.read.reset(fds[0]);
  p.write.reset(fds[1]);
}

void set_nonblocking(int fd) {
  fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
}

// The child's environment: ours with `changes` applied.
std::vector<std::string> child_environment(const std::vector<std::string>& changes) {
  std::vector<std::string> env;
  for (char** e = environ; e && *e; ++e)
    env.emplace_back(*e);
  for (const auto& change : changes) {
    const std::string name = change.substr(0, change.find('='));
    std::erase_if(
        env, [&](const std::string& v) { return v.compare(0, name.size() + 1, name + "=") == 0; });
    if (change.find('=') != std::string::npos)
      env.push_back(change);
  }
  return env;
}

std::vector<char*> pointers(std::vector<std::string>& strings) {
  std::vector<char*> out;
  for (auto& s : strings)
    out.push_back(s.data());
  out.push_back(nullptr);
  return out;
}

// In the child, between fork and exec: only async-signal-safe calls.
[[noreturn]] void exec_child(char* const* argv, char* const* envp, int in, int out, int err,
                             int report) {
  setpgid(0, 0);
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  sigaction(SIGPIPE, &dfl, nullptr);
  sigset_t none;
  sigemptyset(&none);
  sigprocmask(SIG_SETMASK, &none, nullptr);
  if (dup2(in, 0) < 0 || dup2(out, 1) < 0 || dup2(err, 2) < 0) {
    int e = errno;
    (void)!write(report, &e, sizeof e);
    _exit(127);
  }
  execvpe(argv[0], argv, envp);
  int e = errno;
  (void)!write(report, &e, sizeof e);
  _exit(127);
}

}  // namespace

std::string program_name(const std::vector<std::string>& argv) {
  const std::string& program = argv.at(0);
  std::string base = program.substr(program.find_last_of('/') + 1);
  if (base.compare(0, 6, "python") == 0 && base.find_first_of("0123456789") == 6)
    base = "python";  // python3, python3.11
  static const char* const kInterpreters[] = {"python", "sh",   "bash", "dash",    "zsh",   "perl",
                                              "ruby",   "node", "env",  "Rscript", "julia", "lua"};
  if (std::find(std::begin(kInterpreters), std::end(kInterpreters), base) ==
      std::end(kInterpreters))
    return program;
  for (std::size_t i = 1; i < argv.size(); ++i) {
    const std::string& arg = argv[i];
    if (arg == "-c" || arg == "-e")
      return program;
    if (arg == "-m" && i + 1 < argv.size())
      return program + " -m " + argv[i + 1];
    if (base == "python" && (arg == "-W" || arg == "-X")) {
      ++i;  // an option with a value
      continue;
    }
    if (arg.empty() || arg[0] == '-')
      continue;
    if (base == "env") {
      if (arg.find('=') != std::string::npos)
        continue;  // NAME=VALUE
      return program + " " +
             program_name({argv.begin() + static_cast<std::ptrdiff_t>(i), argv.end()});
    }
    return program + " " + arg;
  }
  return program;
}

std::string stderr_says(const std::string& first_line) {
  return first_line.empty() ? " (nothing on stderr)" : "; its stderr says: " + first_line;
}

std::string excerpt(std::string text) {
  text.erase(text.find_last_not_of(" \t\r\n") + 1);
  std::string out;
  for (char c : text.substr(0, 60))
    out += (c >= 32 && c < 127) ? c : '?';
  return "\"" + out + (text.size() > 60 ? "...\"" : "\"");
}

std::string ProcessResult::first_error_line() const {
  std::istringstream lines(error);
  std::string line;
  while (std::getline(lines, line)) {
    const auto begin = line.find_first_not_of(" \t\r");
    if (begin == std::string::npos)
      continue;
    const auto last = line.find_last_not_of(" \t\r");
    line = line.substr(begin, last - begin + 1);
    // A policy's stderr reaches our one-line message: control bytes (NUL, escape sequences)
    // must not reach the terminal or split the line.
    for (char& c : line) {
      const auto byte = static_cast<unsigned char>(c);
      if ((byte < 0x20 && byte != '\t') || byte == 0x7f)
        c = '?';
    }
    return line;
  }
  return "";
}

std::string ProcessResult::describe(const ProcessOptions& options) const {
  std::ostringstream out;
  switch (end) {
    case End::exited:
      out << "exited with status " << code;
      break;
    case End::signalled:
      out << "was killed by signal " << code << " (" << strsignal(code) << ")";
      break;
    case End::timed_out:
      out << "timed out after " << options.timeout_seconds << " s";
      break;
    case End::output_limit:
      out << "printed more than " << options.max_output << " bytes on standard output";
      break;
  }
  return out.str();
}

IgnoreSigpipe::IgnoreSigpipe() {
  struct sigaction ignore {};
  ignore.sa_handler = SIG_IGN;
  sigemptyset(&ignore.sa_mask);
  sigaction(SIGPIPE, &ignore, &m_saved);
}

IgnoreSigpipe::~IgnoreSigpipe() {
  sigaction(SIGPIPE, &m_saved, nullptr);
}

bool drain_available(int fd, std::string& sink, std::size_t keep, bool& overflow) {
  char buffer[65536];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n > 0) {
      const std::size_t room = sink.size() < keep ? keep - sink.size() : 0;
      sink.append(buffer, std::min<std::size_t>(room, static_cast<std::size_t>(n)));
      if (static_cast<std::size_t>(n) > room)
        overflow = true;
      continue;
    }
    if (n == 0)
      return false;
    if (errno == EINTR)
      continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK)
      return true;
    return false;  // a read error ends the stream like EOF
  }
}

ChildPipes start_child(const std::vector<std::string>& argv,
                       const std::vector<std::string>& environment, bool pipe_stdin) {
  if (argv.empty())
    throw Error("no command to run");
  Pipe in, out, err, report;
  Fd null_in;
  if (pipe_stdin) {
    make_pipe(in);
  } else {
    null_in.reset(::open("/dev/null", O_RDONLY | O_CLOEXEC));
    if (!null_in.open())
      throw Error(std::string("cannot open /dev/null: ") + std::strerror(errno));
  }
  make_pipe(out);
  make_pipe(err);
  make_pipe(report);

  std::vector<std::string> args = argv;
  std::vector<std::string> env = child_environment(environment);
  std::vector<char*> arg_ptrs = pointers(args);
  std::vector<char*> env_ptrs = pointers(env);

  const pid_t pid = fork();
  if (pid < 0)
    throw Error(std::string("cannot fork: ") + std::strerror(errno));
  if (pid == 0) {
    exec_child(arg_ptrs.data(), env_ptrs.data(), pipe_stdin ? in.read.get() : null_in.get(),
               out.write.get(), err.write.get(), report.write.get());
  }
  setpgid(pid, pid);  // also in the child; whichever runs first wins the race
  in.read.close();
  null_in.close();
  out.write.close();
  err.write.close();
  report.write.close();

  // execvp either succeeds (the close-on-exec pipe closes) or reports its errno.
  int exec_errno = 0;
  ssize_t got;
  do {
    got = ::read(report.read.get(), &exec_errno, sizeof exec_errno);
  } while (got < 0 && errno == EINTR);
  if (got == static_cast<ssize_t>(sizeof exec_errno)) {
    int status;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    throw Error("cannot run " + quote(argv[0]) + ": " + std::strerror(exec_errno));
  }
  ChildPipes child;
  child.pid = pid;
  child.in = in.write.release();
  child.out = out.read.release();
  child.err = err.read.release();
  if (child.in >= 0)
    set_nonblocking(child.in);
  set_nonblocking(child.out);
  set_nonblocking(child.err);
  return child;
}

ProcessResult run_process(const std::vector<std::string>& argv, const ProcessOptions& options) {
  if (argv.empty())
    throw Error("no command to run");
  IgnoreSigpipe ignore_sigpipe;
  const auto start = Clock::now();
  const auto deadline = start + std::chrono::duration_cast<Clock::duration>(
                                    std::chrono::duration<double>(options.timeout_seconds));
  const ChildPipes child = start_child(argv, options.environment, options.input.has_value());
  const pid_t pid = child.pid;
  Pipe in, out, err;
  in.write.reset(child.in);
  out.read.reset(child.out);
  err.read.reset(child.err);

  ProcessResult result;
  std::size_t written = 0;
  bool killed = false;
  bool reaped = false;
  int status = 0;

  auto kill_group = [&](ProcessResult::End why) {
    kill(-pid, SIGKILL);
    if (!reaped)
      kill(pid, SIGKILL);  // in case it left the group
    result.end = why;
    killed = true;
  };

  while (!killed && (out.read.open() || err.read.open() || !reaped)) {
    if (options.input && in.write.open() && written == options.input->size())
      in.write.close();
    std::vector<pollfd> fds;
    if (in.write.open())
      fds.push_back({in.write.get(), POLLOUT, 0});
    if (out.read.open())
      fds.push_back({out.read.get(), POLLIN, 0});
    if (err.read.open())
      fds.push_back({err.read.get(), POLLIN, 0});
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    if (left.count() <= 0) {
      kill_group(ProcessResult::End::timed_out);
      break;
    }
    // With every pipe closed, only the exit is awaited: wake up now and then to look for it.
    const int wait_ms = fds.empty() ? std::min<int>(10, static_cast<int>(left.count()))
                                    : static_cast<int>(std::min<long long>(left.count(), 1000));
    const int ready = poll(fds.data(), fds.size(), wait_ms);
    if (ready < 0 && errno != EINTR)
      throw Error(std::string("poll failed: ") + std::strerror(errno));
    for (const pollfd& p : fds) {
      if (p.revents == 0)
        continue;
      if (p.fd == in.write.get()) {
        const ssize_t n =
            ::write(p.fd, options.input->data() + written, options.input->size() - written);
        if (n > 0) {
          written += static_cast<std::size_t>(n);
        } else if (n < 0 && errno != EAGAIN && errno != EINTR) {
          in.write.close();  // EPIPE: the child does not want the rest
        }
      } else if (p.fd == out.read.get()) {
        bool overflow = false;
        if (!drain_available(p.fd, result.output, options.max_output, overflow))
          out.read.close();
        if (overflow)
          kill_group(ProcessResult::End::output_limit);
      } else if (p.fd == err.read.get()) {
        bool overflow = false;
        if (!drain_available(p.fd, result.error, options.max_error, overflow))
          err.read.close();
      }
    }
    if (!reaped) {
      const pid_t w = waitpid(pid, &status, WNOHANG);
      if (w == pid)
        reaped = true;
    }
  }
  if (!reaped) {
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
  }
  result.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  if (!killed) {
    if (WIFEXITED(status)) {
      result.end = ProcessResult::End::exited;
      result.code = WEXITSTATUS(status);
    } else if (WIFSIGNALED(status)) {
      result.end = ProcessResult::End::signalled;
      result.code = WTERMSIG(status);
    }
  }
  return result;
}

}  // namespace eq::process
