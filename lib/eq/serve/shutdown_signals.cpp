#include "eq/serve/shutdown_signals.hpp"

#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "eq/error.hpp"

namespace eq::serve {
namespace {

// The pipe from the handler to the waiting thread: [0] is read, [1] written, both non-blocking. A
// byte is a signal's number, or 0 for stop(). Made once and never closed, so that a handler
// running in any thread at any time writes into this pipe and nowhere else.
int g_pipe[2] = {-1, -1};

sigset_t shutdown_signal_set() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  return set;
}

extern "C" void on_shutdown_signal(int signal) {
  const int saved = errno;
  const auto byte = static_cast<unsigned char>(signal);
  [[maybe_unused]] const ssize_t written = ::write(g_pipe[1], &byte, 1);
  errno = saved;
}

// Makes the pipe and installs the handler for both signals, once per process.
void install_handler() {
  static const bool installed = [] {
    if (::pipe2(g_pipe, O_CLOEXEC | O_NONBLOCK) != 0) {
      throw Error(std::string("cannot make the shutdown pipe: ") + std::strerror(errno));
    }
    struct sigaction action {};
    action.sa_handler = on_shutdown_signal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESTART;
    sigaction(SIGINT, &action, nullptr);
    sigaction(SIGTERM, &action, nullptr);
    return true;
  }();
  (void)installed;
}

// The next byte of the pipe, waiting for it; -1 when reading fails.
int next_byte() {
  for (;;) {
    unsigned char byte = 0;
    const ssize_t got = ::read(g_pipe[0], &byte, 1);
    if (got == 1) {
      return byte;
    }
    if (got < 0 && errno != EAGAIN && errno != EINTR) {
      return -1;
    }
    pollfd readable{g_pipe[0], POLLIN, 0};
    ::poll(&readable, 1, -1);
  }
}

}  // namespace

void block_shutdown_signals() {
  const sigset_t set = shutdown_signal_set();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

ShutdownWaiter::ShutdownWaiter(std::function<void(int)> on_signal)
    : m_on_signal(std::move(on_signal)) {
  install_handler();
  unsigned char stale = 0;
  while (::read(g_pipe[0], &stale, 1) == 1) {
    // what an earlier waiter left (its stop, or signals after it): not for this one
  }
  m_thread = std::thread([this] {
    // The one thread of eq-serve's own with the signals unblocked: a signal the process gets is
    // handled here unless a thread eq-serve did not start takes it first (then its handler runs
    // there). Either way the byte arrives in the pipe.
    const sigset_t set = shutdown_signal_set();
    pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
    const int byte = next_byte();
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
    if (byte > 0) {
      m_received = byte;
      m_on_signal(byte);
    }
  });
}

void ShutdownWaiter::stop() {
  if (m_thread.joinable()) {
    on_shutdown_signal(0);  // ends the wait (a signal that came first was taken already)
    m_thread.join();
  }
}

ShutdownWaiter::~ShutdownWaiter() {
  stop();
}

}  // namespace eq::serve
