#pragma once
// Order-preserving parallel work over a stream: the engine behind -j N.
//
// run_in_order() pulls tasks from `next` on the calling thread, runs `work(task, worker)` on
// `threads` worker threads, and hands every result to `emit`, in the order the tasks came,
// whatever order they finish in. At most `window` tasks are in flight (pulled but not yet
// emitted), so memory is bounded by the window, not by the length of the stream. `worker` is
// the index (0 .. threads-1) of the thread running the task, for per-worker state such as a
// scorer's buffers.
//
// A result is emitted as soon as it and every result before it are done, whether or not the
// window is full and while `next` may be blocked waiting for input: with threads > 1, `emit`
// runs on a thread of its own. So in a closed loop (one frame in flight: the next frame is sent
// only when the answer to this one has come back) frame n's output leaves before frame n + 1
// is waited for (man eq(7), CLOSED LOOP). `next` runs on the calling thread only, `emit` on one
// thread only; neither needs a lock for its own state.
//
// With threads == 1 no thread is started: each task is worked and emitted before the next is
// pulled, exactly as a plain loop would (a one-frame control loop pays nothing for -j).
//
// An exception thrown by `work` is carried over and rethrown when its task's turn to be emitted
// comes, so everything emitted before it is whole and in order; nothing after it is emitted.
// One thrown by `next` is rethrown after the tasks pulled before it have been emitted (as in a
// plain loop); an error among them comes first. One thrown by `emit` (or a task's) stops the
// run as soon as `next` returns: `interrupt`, when given, is called on the failing thread to
// end a wait of `next` for input that may never come (a closed loop waits for this very
// answer), and `next` should then throw. Either way every thread is stopped and joined before
// run_in_order returns or throws; tasks not yet started are dropped.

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
                  const std::function<void(Result&)>& emit,
                  const std::function<void()>& interrupt = {}) {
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
  // Signalled on every change: a slot queued, done or emitted, reading ended, stop.
  std::condition_variable changed;
  std::deque<std::shared_ptr<Slot>> queued;     // waiting for a worker
  std::deque<std::shared_ptr<Slot>> in_flight;  // pulled and not yet emitted, in task order
  bool reading_done = false;
  bool stop = false;
  std::exception_ptr failure;  // the first error in task order (work or emit)

  auto worker_loop = [&](int worker) {
    for (;;) {
      std::shared_ptr<Slot> slot;
      {
        std::unique_lock lock(mutex);
        changed.wait(lock, [&] { return stop || !queued.empty(); });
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
      changed.notify_all();
    }
  };
  auto emitter_loop = [&] {
    for (;;) {
      std::shared_ptr<Slot> slot;
      {
        std::unique_lock lock(mutex);
        changed.wait(lock, [&] {
          return stop || (!in_flight.empty() && in_flight.front()->done) ||
                 (reading_done && in_flight.empty());
        });
        if (stop || in_flight.empty())
          return;
        slot = in_flight.front();
      }
      try {
        if (slot->error)
          std::rethrow_exception(slot->error);
        emit(*slot->result);
      } catch (...) {
        {
          std::lock_guard lock(mutex);
          failure = std::current_exception();
          stop = true;
        }
        changed.notify_all();
        if (interrupt)
          interrupt();
        return;
      }
      {
        std::lock_guard lock(mutex);
        in_flight.pop_front();  // emitted: room in the window
      }
      changed.notify_all();
    }
  };

  std::vector<std::thread> workers;
  std::thread emitter;
  auto stop_threads = [&] {
    {
      std::lock_guard lock(mutex);
      reading_done = true;
    }
    changed.notify_all();
    if (emitter.joinable())
      emitter.join();  // it emits what is in flight, or has stopped at an error
    {
      std::lock_guard lock(mutex);
      stop = true;
    }
    changed.notify_all();
    for (auto& t : workers)
      t.join();
    workers.clear();
  };

  std::exception_ptr read_error;
  try {
    for (int i = 0; i < threads; ++i)
      workers.emplace_back(worker_loop, i);
    emitter = std::thread(emitter_loop);
    window = std::max<std::size_t>(window, 1);
    for (;;) {
      {
        std::unique_lock lock(mutex);
        changed.wait(lock, [&] { return stop || in_flight.size() < window; });
        if (stop)
          break;
      }
      std::optional<Task> task;
      try {
        task = next();
      } catch (...) {
        read_error = std::current_exception();
        break;
      }
      if (!task)
        break;
      auto slot = std::make_shared<Slot>();
      slot->task = std::move(*task);
      {
        std::lock_guard lock(mutex);
        if (stop)
          break;
        queued.push_back(slot);
        in_flight.push_back(std::move(slot));
      }
      changed.notify_all();
    }
  } catch (...) {
    stop_threads();
    throw;
  }
  stop_threads();
  if (failure)
    std::rethrow_exception(failure);
  if (read_error)
    std::rethrow_exception(read_error);
}

}  // namespace eq::batch
