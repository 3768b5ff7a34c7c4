// run_in_order (lib/eq/batch/ordered_pool.hpp): results come out in task order whatever order
// the workers finish in, at most `window` tasks are in flight, errors surface in order, and one
// thread is a plain loop.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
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

TEST(BatchOrderedPool, WorkerCount) {
  EXPECT_EQ(eq::batch::worker_count(3), 3);
  EXPECT_GE(eq::batch::worker_count(0), 1);
  EXPECT_THROW(eq::batch::worker_count(-1), eq::UsageError);
}

}  // namespace
