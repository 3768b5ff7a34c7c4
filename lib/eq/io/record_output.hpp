#pragma once
// The JSON Lines records a tool writes beside its frames (eq-canon -t, eq-orbit --index).
//
// Two kinds of destination (man eq(7), CLOSED LOOP):
//   file    a regular file, or a name that does not exist yet: written whole or not at all
//           (AtomicFile), committed by commit() at the end of the run; nothing of it is seen
//           before then. eq-canon commits before its last frame leaves, so a one-frame pipeline
//           finds the record when the policy answers.
//   stream  anything else that opens for writing: a FIFO (mkfifo), a pipe (/dev/fd/N, bash's
//           process substitution), a terminal, a character device. Each record is written
//           whole and flushed by write(), so the caller writes record n before frame n leaves
//           and a reader at the other end finds record n when the answer to frame n arrives.
//           Opening a FIFO waits until a reader has it open (as a shell's > does): the records
//           in a FIFO live only while one of its ends is open, so a run that ended before its
//           reader came would lose them. eq-uncanon opens its FIFO when it starts.
// Not thread-safe.

#include <optional>
#include <string>
#include <string_view>

#include "eq/io/atomic_file.hpp"

namespace eq::io {

class RecordOutput {
 public:
  // Opens `path`; `what` names it in messages ("the transform records"). Throws eq::Error when
  // it cannot be opened or its temporary file made.
  RecordOutput(const std::string& path, std::string what);
  ~RecordOutput();
  RecordOutput(const RecordOutput&) = delete;
  RecordOutput& operator=(const RecordOutput&) = delete;

  bool streaming() const { return m_fd >= 0; }
  // Writes `lines` (whole lines, each ending in '\n'); a stream gets them at once. Throws
  // eq::Error naming the destination when writing fails.
  void write(std::string_view lines);
  // Commits a file (AtomicFile::commit); a stream is closed. Call once, at the end of a run
  // that succeeded; without it a file is never made.
  void commit();

 private:
  std::string m_path;
  std::string m_what;
  int m_fd = -1;                     // a stream's descriptor
  std::optional<AtomicFile> m_file;  // a file's
};

// True when `path` names a stream in the sense above: it exists and is not a regular file or a
// folder (stat(2) follows links, so /dev/fd/N of a pipe is a stream).
bool is_stream_path(const std::string& path);

}  // namespace eq::io
