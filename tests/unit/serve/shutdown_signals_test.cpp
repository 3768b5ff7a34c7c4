// Clean shutdown on SIGTERM and SIGINT (shutdown_signals.hpp), also when the process holds a
// thread it did not start with the signals unblocked, as OpenBLAS's pool is (started by its
// library constructor before main): a SIGTERM sent to the process, or to that very thread,
// reaches the callback and does not kill the process.
#include "eq/serve/shutdown_signals.hpp"

#include <gtest/gtest.h>
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

namespace eq::serve {
namespace {

// A thread with every signal unblocked that sleeps until told to end.
class ForeignThread {
 public:
  ForeignThread() {
    sigset_t none;
    sigemptyset(&none);
    sigset_t saved;
    pthread_sigmask(SIG_SETMASK, &none, &saved);  // the new thread inherits an empty mask
    m_thread = std::thread([this] {
      std::unique_lock<std::mutex> lock(m_mutex);
      m_wake.wait(lock, [this] { return m_done; });
    });
    pthread_sigmask(SIG_SETMASK, &saved, nullptr);
  }
  ~ForeignThread() {
    {
      std::lock_guard<std::mutex> lock(m_mutex);
      m_done = true;
    }
    m_wake.notify_all();
    m_thread.join();
  }
  pthread_t handle() { return m_thread.native_handle(); }

 private:
  std::mutex m_mutex;
  std::condition_variable m_wake;
  bool m_done = false;
  std::thread m_thread;
};

bool wait_for(const std::atomic<int>& value) {
  for (int i = 0; i < 500 && value == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return value != 0;
}

TEST(ShutdownSignals, ASignalTakenByAThreadEqServeDidNotStartStillStopsIt) {
  ForeignThread foreign;
  block_shutdown_signals();
  for (int signal : {SIGTERM, SIGINT}) {
    std::atomic<int> got{0};
    ShutdownWaiter waiter([&](int s) { got = s; });
    pthread_kill(foreign.handle(), signal);  // the worst case: exactly that thread takes it
    ASSERT_TRUE(wait_for(got)) << signal;
    EXPECT_EQ(got, signal);
    EXPECT_EQ(waiter.received(), signal);
    waiter.stop();
  }
}

TEST(ShutdownSignals, ASignalToTheProcessReachesTheCallbackOnce) {
  ForeignThread foreign;
  block_shutdown_signals();
  std::atomic<int> got{0};
  std::atomic<int> calls{0};
  ShutdownWaiter waiter([&](int s) {
    got = s;
    ++calls;
  });
  ::kill(::getpid(), SIGTERM);
  ASSERT_TRUE(wait_for(got));
  ::kill(::getpid(), SIGTERM);  // a second one is dropped, not fatal
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  waiter.stop();
  EXPECT_EQ(got, SIGTERM);
  EXPECT_EQ(calls, 1);
}

TEST(ShutdownSignals, StopEndsTheWaitWithoutASignal) {
  block_shutdown_signals();
  std::atomic<int> calls{0};
  ShutdownWaiter waiter([&](int) { ++calls; });
  waiter.stop();
  EXPECT_EQ(waiter.received(), 0);
  EXPECT_EQ(calls, 0);
}

}  // namespace
}  // namespace eq::serve
