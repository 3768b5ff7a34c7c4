#pragma once
// The progress line of a batch run, on standard error when it is a terminal.
//
// "eq-canon: 1200/5000 frames, 340 frames/s, ETA 0:11" (or "1200 frames, 340 frames/s" when
// the total is not known), first drawn after one second (so a short run prints nothing), then
// redrawn in place with a carriage return at most every quarter of a second, and ended with a
// newline by finish(). When standard error is not a terminal nothing
// is ever written, so logs and pipelines see only the tool's diagnostics. Not thread-safe: call
// it from the thread that emits results.

#include <chrono>
#include <optional>
#include <string>

namespace eq::batch {

class Progress {
 public:
  // Enabled when `enabled` and standard error is a terminal; `total` is the number of frames
  // expected, when known.
  Progress(bool enabled, std::optional<long> total);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // Counts one more frame done (skipped or failed ones count too).
  void advance();
  // Draws the final line and a newline (once; the destructor calls it too).
  void finish();
  bool enabled() const { return m_enabled; }

  // The line for `done` frames after `seconds`, as drawn (without "\r"); for tests.
  static std::string line(long done, std::optional<long> total, double seconds);

 private:
  void draw();

  bool m_enabled;
  std::optional<long> m_total;
  long m_done = 0;
  std::chrono::steady_clock::time_point m_start;
  std::chrono::steady_clock::time_point m_last_draw;
  bool m_drawn = false;
  bool m_finished = false;
};

// The number of non-blank lines of a regular file, counted without parsing (for the ETA of a
// record file); nothing for standard input ("-"), a pipe or a file that cannot be read.
std::optional<long> count_lines(const std::string& path);

}  // namespace eq::batch
