#pragma once
// Order-preserving parallel work over a stream: the engine behind -j N.
//
// run_in_order() pulls tasks from `next` on the calling thread, runs `work(task, worker)` on
// `threads` worker threads, and hands every result to `emit` on the calling thread, in the
// order the tasks came, whatever order they finish in. At most `window` tasks are in flight
// (pulled but not yet emitted), so memory is bounded by the window, not by the length of the
// stream. `worker` is the index (0 .. threads-1) of the thread running the task, for per-worker
// state such as a scorer's buffers.
//
// With threads == 1 no thread is started: each task is worked and emitted before the next is
// pulled, exactly as a plain loop would (a one-frame control loop pays nothing for -j).
//
// An exception thrown by `work` is carried to the calling thread and rethrown when its task's
// turn to be emitted comes, so everything emitted before it is whole and in order. One thrown
// by `next` is rethrown after the tasks pulled before it have been emitted (as in a plain
// loop); one thrown by `emit` is rethrown at once. Either way the workers are stopped and joined
// before run_in_order returns or throws; tasks not yet started are dropped.

#include <algorithm>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

namespace eq::batch {

// The number of workers -j N asks for: N itself, or the number of cores for 0. Throws
// eq::UsageError for a negative N.
int worker_count(int requested);

template <class Task, class Result>
void run_in_order(int threads, std::size_t window, const std::function<std::optional<Task>()>& next,
                  const std::function<Result(Task&, int worker)>& work,
                  const std::function<void(Result&)>& emit) {
  if (threads <= 1) {
    while (std::optional<Task> task = next()) {
      Result result = work(*task, 0);
      emit(result);
    }
    return;
  }
  struct Slot {
    Task task;
    std::optional<Result> result;
    std::exception_ptr error;
    bool done = false;
  };
  std::mutex mutex;
  std::condition_variable work_ready;  // a slot was queued, or stop
  std::condition_variable slot_done;   // a slot finished
  std::deque<std::shared_ptr<Slot>> queued;
  bool stop = false;

  auto worker_loop = [&](int worker) {
    for (;;) {
      std::shared_ptr<Slot> slot;
      {
        std::unique_lock lock(mutex);
        work_ready.wait(lock, [&] { return stop || !queued.empty(); });
        if (stop)
          return;
        slot = std::move(queued.front());
        queued.pop_front();
      }
      std::optional<Result> result;
      std::exception_ptr error;
      try {
        result.emplace(work(slot->task, worker));
      } catch (...) {
        error = std::current_exception();
      }
      {
        std::lock_guard lock(mutex);
        slot->result = std::move(result);
        slot->error = error;
        slot->done = true;
      }
      slot_done.notify_all();
    }
  };

  std::vector<std::thread> workers;
  auto stop_workers = [&] {
    {
      std::lock_guard lock(mutex);
      stop = true;
    }
    work_ready.notify_all();
    for (auto& t : workers)
      t.join();
    workers.clear();
  };

  std::deque<std::shared_ptr<Slot>> in_flight;  // in task order
  auto emit_oldest = [&] {
    std::shared_ptr<Slot> slot = in_flight.front();
    {
      std::unique_lock lock(mutex);
      slot_done.wait(lock, [&] { return slot->done; });
    }
    in_flight.pop_front();
    if (slot->error)
      std::rethrow_exception(slot->error);
    emit(*slot->result);
  };

  try {
    for (int i = 0; i < threads; ++i)
      workers.emplace_back(worker_loop, i);
    window = std::max<std::size_t>(window, 1);
    for (;;) {
      std::optional<Task> task;
      try {
        task = next();
      } catch (...) {
        // The tasks pulled before the bad one are finished and emitted first, as a plain loop
        // would have; an error among them comes first.
        const std::exception_ptr error = std::current_exception();
        while (!in_flight.empty())
          emit_oldest();
        std::rethrow_exception(error);
      }
      if (!task)
        break;
      auto slot = std::make_shared<Slot>();
      slot->task = std::move(*task);
      {
        std::lock_guard lock(mutex);
        queued.push_back(slot);
      }
      work_ready.notify_one();
      in_flight.push_back(std::move(slot));
      while (in_flight.size() >= window)
        emit_oldest();
    }
    while (!in_flight.empty())
      emit_oldest();
  } catch (...) {
    stop_workers();
    throw;
  }
  stop_workers();
}

}  // namespace eq::batch
