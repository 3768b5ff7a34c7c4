#pragma once
// The step log: every step the proxy served, in the run-log form `eq-check runs` audits (man
// eq-check(1), RUN LOGS; check/runs_audit.hpp), written by a thread of its own.
//
// Folder layout (DIR is --log DIR, made when missing; a DIR that already holds steps.jsonl is
// refused, so that two runs never mix):
//   DIR/steps.jsonl          one JSON line per step, in the order the steps finished:
//     {"step": N, "observation": "obs/00000N.png", "transform": {...eq-canon's record...},
//      "canonical_action": ..., "executed_action": ..., "instruction": "...",
//      "image": "/images/cam_high", "layout": "chw", "eq_approximate": true, "proxy_ms": 0.8,
//      "executed_float32": ["/actions"]}
//     (instruction only when the request had one; image: the member canonicalized; layout:
//     how its array held the pixels, "hwc" or "chw" (a grey H x W image: "hwc");
//     eq_approximate only when the schema's world map is an approximation; proxy_ms:
//     StepEntry; executed_float32 only when the answer held single-precision values: the JSON
//     Pointers, into executed_action, of the values that were rounded to float32 when sent, so
//     that eq-check runs compares them in that precision);
//   DIR/obs/00000N.png       the camera image as the client sent it (before canonicalization);
//   DIR/schema.json          the action schema of the run, for eq-check runs -s DIR/schema.json.
// A step's image is encoded and written (under a temporary name, then renamed) before its line,
// and each line is flushed as it is written, so a line never names a missing image.
//
// push() only moves the step into a queue (a lock and a notify: microseconds); the PNG encoding
// and the writes happen on the writer thread. close() (also the destructor) writes every queued
// step, then stops the thread: nothing pushed before it is lost. A write failure is reported
// once on stderr and the log stops (the proxy keeps serving); failed() says so.

#include <condition_variable>
#include <cstdio>
#include <deque>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "eq/action/json.hpp"

namespace eq::serve {

struct StepEntry {
  cv::Mat observation;  // 8-bit, as the client sent it
  nlohmann::json transform;
  action::Json canonical_action;
  action::Json executed_action;
  std::optional<std::string> instruction;
  std::string image;   // the member path of the camera image (its JSON Pointer)
  std::string layout;  // "hwc" or "chw"; empty: not logged
  bool approximate = false;
  // JSON Pointers into executed_action of the values the answer sent as float32 (logged as
  // "executed_float32" when not empty): executed_action holds what was sent, so these are
  // the mapped values rounded to single precision.
  std::vector<std::string> executed_float32;
  // The proxy's own time on the request's path (decoding, canonicalization, encoding, and the
  // same for the answer; not the server's time nor the sockets'), in ms; logged as "proxy_ms"
  // when >= 0 (eq-check runs ignores it).
  double proxy_ms = -1.0;
};

class StepLog {
 public:
  // Creates DIR, DIR/obs and DIR/schema.json and opens DIR/steps.jsonl; throws eq::Error.
  StepLog(const std::string& dir, const action::Json& schema);
  ~StepLog();
  StepLog(const StepLog&) = delete;
  StepLog& operator=(const StepLog&) = delete;

  void push(StepEntry entry);
  // Writes every queued step and joins the writer; idempotent.
  void close();
  bool failed() const;
  long written() const;

 private:
  void run();
  void write_step(long step, const StepEntry& entry);

  std::string m_dir;
  std::FILE* m_lines = nullptr;
  mutable std::mutex m_mutex;
  std::condition_variable m_ready;
  std::deque<StepEntry> m_queue;
  bool m_closing = false;
  bool m_failed = false;
  long m_written = 0;
  std::thread m_thread;
};

}  // namespace eq::serve
