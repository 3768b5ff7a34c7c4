#pragma once
// Clean shutdown on SIGINT and SIGTERM.
//
// block_shutdown_signals() blocks both signals in the calling thread; called first in main, every
// thread eq-serve starts inherits the mask, so none of them is interrupted at a random point. But a
// process may hold threads it did not start: a library's constructor can start threads before main
// (OpenBLAS, Debian's libblas.so.3 on many machines, starts its pool so), and those have the
// signals unblocked, so the kernel may hand a SIGTERM to one of them. Hence ShutdownWaiter also
// installs a handler for both signals: whichever thread a signal reaches, the handler only writes
// its number to a pipe (async-signal-safe), and the waiter's own thread, the one eq-serve thread
// with the signals unblocked, reads the pipe and calls the callback once (the fronts stop
// listening, finish the requests in flight, and main then closes the step log). Without the
// handler, a signal delivered to such a thread killed the proxy with status 143 and no log closed
// (seen on a fresh Debian 12 with OpenBLAS). stop() ends the wait without a signal (after an error)
// and puts the default actions back. One ShutdownWaiter at a time.

#include <atomic>
#include <functional>
#include <thread>

namespace eq::serve {

void block_shutdown_signals();

class ShutdownWaiter {
 public:
  // Installs the handlers and starts the waiting thread. Throws eq::Error when the pipe cannot be
  // made.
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
