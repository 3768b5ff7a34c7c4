#pragma once
// Clean shutdown on SIGINT and SIGTERM.
//
// block_shutdown_signals() blocks both signals in the calling thread; called first in main,
// before any thread starts, every thread inherits the mask, so no thread is interrupted at a
// random point. ShutdownWaiter then waits for either signal on a thread of its own (sigwait)
// and calls its callback once (the fronts stop listening, finish the requests in flight, and
// main then closes the step log). stop() ends the wait without a signal (after an error).

#include <atomic>
#include <functional>
#include <thread>

namespace eq::serve {

void block_shutdown_signals();

class ShutdownWaiter {
 public:
  explicit ShutdownWaiter(std::function<void(int)> on_signal);
  ~ShutdownWaiter();
  ShutdownWaiter(const ShutdownWaiter&) = delete;
  ShutdownWaiter& operator=(const ShutdownWaiter&) = delete;

  // The signal received, or 0.
  int received() const { return m_received; }
  void stop();

 private:
  std::function<void(int)> m_on_signal;
  std::atomic<int> m_received{0};
  std::thread m_thread;
};

}  // namespace eq::serve
