// run_in_order (lib/eq/batch/ordered_pool.hpp): results come out in task order whatever order
// the workers finish in, at most `window` tasks are in flight, errors surface in order, and one
// thread is a plain loop.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

#include "eq/batch/ordered_pool.hpp"
#include "eq/error.hpp"

namespace {

using eq::batch::run_in_order;

// Runs tasks 0..count-1, where task i sleeps for a time that makes later tasks finish first,
// and records everything the engine did.
struct Trace {
  std::vector<int> emitted;
  std::set<std::thread::id> threads_seen;
  std::set<int> workers_seen;
  int max_in_flight = 0;
};

Trace traced_run(int threads, std::size_t window, int count, int throw_at = -1) {
  Trace r;
  std::mutex mutex;
  int pulled = 0;
  std::atomic<int> in_flight{0};
  const std::function<std::optional<int>()> next = [&]() -> std::optional<int> {
    if (pulled == count)
      return std::nullopt;
    r.max_in_flight = std::max(r.max_in_flight, ++in_flight);
    return pulled++;
  };
  const std::function<int(int&, int)> work = [&](int& task, int worker) {
    std::this_thread::sleep_for(std::chrono::microseconds(200 * ((count - task) % 7)));
    {
      std::lock_guard lock(mutex);
      r.threads_seen.insert(std::this_thread::get_id());
      r.workers_seen.insert(worker);
    }
    if (task == throw_at)
      throw eq::Error("task " + std::to_string(task) + " failed");
    return task * 10;
  };
  const std::function<void(int&)> emit = [&](int& result) {
    --in_flight;
    r.emitted.push_back(result);
  };
  run_in_order<int, int>(threads, window, next, work, emit);
  return r;
}

std::vector<int> tens(int count) {
  std::vector<int> v;
  for (int i = 0; i < count; ++i)
    v.push_back(i * 10);
  return v;
}

TEST(BatchOrderedPool, OneThreadIsAPlainLoopOnTheCallingThread) {
  const Trace r = traced_run(1, 8, 20);
  EXPECT_EQ(r.emitted, tens(20));
  EXPECT_EQ(r.threads_seen, std::set<std::thread::id>{std::this_thread::get_id()});
  EXPECT_EQ(r.max_in_flight, 1);
}

TEST(BatchOrderedPool, ManyThreadsKeepTheOrderAndTheWindow) {
  for (int threads : {2, 3, 5}) {
    const std::size_t window = 2 * static_cast<std::size_t>(threads);
    const Trace r = traced_run(threads, window, 200);
    EXPECT_EQ(r.emitted, tens(200)) << threads << " threads";
    EXPECT_LE(r.max_in_flight, static_cast<int>(window)) << threads << " threads";
    EXPECT_GE(r.threads_seen.size(), 2u) << "work ran on the workers";
    EXPECT_EQ(r.threads_seen.count(std::this_thread::get_id()), 0u);
    for (int w : r.workers_seen) {
      EXPECT_GE(w, 0);
      EXPECT_LT(w, threads);
    }
  }
}

TEST(BatchOrderedPool, EmptyStream) {
  EXPECT_TRUE(traced_run(3, 6, 0).emitted.empty());
}

TEST(BatchOrderedPool, AWorkErrorComesAfterEverythingBeforeIt) {
  for (int threads : {1, 2, 4}) {
    try {
      traced_run(threads, 8, 50, 17);
      ADD_FAILURE() << "no error";
    } catch (const eq::Error& e) {
      EXPECT_STREQ(e.what(), "task 17 failed");
    }
  }
}

TEST(BatchOrderedPool, ANextErrorComesAfterTheTasksPulledBeforeIt) {
  for (int threads : {1, 2, 4}) {
    std::vector<int> emitted;
    int pulled = 0;
    const std::function<std::optional<int>()> next = [&]() -> std::optional<int> {
      if (pulled == 9)
        throw eq::Error("bad input");
      return pulled++;
    };
    const std::function<int(int&, int)> work = [](int& task, int) { return task * 10; };
    const std::function<void(int&)> emit = [&](int& result) { emitted.push_back(result); };
    EXPECT_THROW((run_in_order<int, int>(threads, 4, next, work, emit)), eq::Error);
    EXPECT_EQ(emitted, tens(9)) << threads << " threads";
  }
}

// A closed loop: task k+1 exists only once the result of task k has been emitted (a robot
// sends the next observation when it has the action). The engine must emit each result while
// `next` waits, whatever the window; a deadlock shows as a timeout in `next`.
TEST(BatchOrderedPool, AClosedLoopGetsEachResultBeforeTheNextTaskExists) {
  for (int threads : {1, 2, 4}) {
    std::mutex mutex;
    std::condition_variable emitted_one;
    int emitted = 0;
    int pulled = 0;
    bool stalled = false;
    const std::function<std::optional<int>()> next = [&]() -> std::optional<int> {
      std::unique_lock lock(mutex);
      if (pulled == 30)
        return std::nullopt;
      if (!emitted_one.wait_for(lock, std::chrono::seconds(5), [&] { return emitted == pulled; })) {
        stalled = true;
        return std::nullopt;
      }
      return pulled++;
    };
    const std::function<int(int&, int)> work = [](int& task, int) { return task * 10; };
    std::vector<int> results;
    const std::function<void(int&)> emit = [&](int& result) {
      std::lock_guard lock(mutex);
      results.push_back(result);
      ++emitted;
      emitted_one.notify_all();
    };
    run_in_order<int, int>(threads, 2 * static_cast<std::size_t>(threads), next, work, emit);
    EXPECT_FALSE(stalled) << threads << " threads: a result waited for the next task";
    EXPECT_EQ(results, tens(30)) << threads << " threads";
  }
}

TEST(BatchOrderedPool, AnEmitErrorStopsTheRun) {
  for (int threads : {1, 2, 4}) {
    int pulled = 0;
    const std::function<std::optional<int>()> next = [&]() -> std::optional<int> {
      return pulled < 1000 ? std::optional<int>(pulled++) : std::nullopt;
    };
    const std::function<int(int&, int)> work = [](int& task, int) { return task; };
    std::vector<int> emitted;
    const std::function<void(int&)> emit = [&](int& result) {
      if (result == 5)
        throw eq::Error("output closed");
      emitted.push_back(result);
    };
    EXPECT_THROW((run_in_order<int, int>(threads, 4, next, work, emit)), eq::Error);
    EXPECT_EQ(emitted, std::vector<int>({0, 1, 2, 3, 4})) << threads << " threads";
    EXPECT_LE(pulled, 5 + 4 + 1) << threads << " threads: the window bounds what was pulled";
  }
}

// A failure on frame n while `next` waits for frame n + 1, which in a closed loop never comes
// (the driver waits for this very answer): `interrupt` ends the wait and the run ends at once.
TEST(BatchOrderedPool, AFailureInterruptsANextThatWaitsForInput) {
  for (int threads : {2, 4}) {
    std::mutex mutex;
    std::condition_variable woken;
    bool interrupted = false;
    int pulled = 0;
    const std::function<std::optional<int>()> next = [&]() -> std::optional<int> {
      std::unique_lock lock(mutex);
      if (pulled == 0)
        return pulled++;
      if (!woken.wait_for(lock, std::chrono::seconds(20), [&] { return interrupted; }))
        return std::nullopt;  // not interrupted: the input "ended" 20 s later
      throw eq::Error("reading was stopped");
    };
    const std::function<int(int&, int)> work = [](int&, int) -> int {
      throw eq::Error("frame 1 is bad");
    };
    const std::function<void(int&)> emit = [](int&) {};
    const std::function<void()> interrupt = [&] {
      std::lock_guard lock(mutex);
      interrupted = true;
      woken.notify_all();
    };
    const auto start = std::chrono::steady_clock::now();
    try {
      run_in_order<int, int>(threads, 4, next, work, emit, interrupt);
      ADD_FAILURE() << "no error";
    } catch (const eq::Error& e) {
      EXPECT_STREQ(e.what(), "frame 1 is bad") << "the failure, not the interrupted read";
    }
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(10));
    EXPECT_TRUE(interrupted);
  }
}

TEST(BatchOrderedPool, WorkerCount) {
  EXPECT_EQ(eq::batch::worker_count(3), 3);
  EXPECT_GE(eq::batch::worker_count(0), 1);
  EXPECT_THROW(eq::batch::worker_count(-1), eq::UsageError);
}

}  // namespace
