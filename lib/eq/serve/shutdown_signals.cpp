#include "eq/serve/shutdown_signals.hpp"

#include <pthread.h>
#include <signal.h>

namespace eq::serve {
namespace {

sigset_t shutdown_signal_set() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGUSR2);  // stop(): ends the wait
  return set;
}

}  // namespace

void block_shutdown_signals() {
  const sigset_t set = shutdown_signal_set();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

ShutdownWaiter::ShutdownWaiter(std::function<void(int)> on_signal)
    : m_on_signal(std::move(on_signal)) {
  m_thread = std::thread([this] {
    const sigset_t set = shutdown_signal_set();
    int signal = 0;
    if (sigwait(&set, &signal) == 0 && signal != SIGUSR2) {
      m_received = signal;
      m_on_signal(signal);
    }
  });
}

void ShutdownWaiter::stop() {
  if (m_thread.joinable()) {
    pthread_kill(m_thread.native_handle(), SIGUSR2);
    m_thread.join();
  }
}

ShutdownWaiter::~ShutdownWaiter() {
  stop();
}

}  // namespace eq::serve
