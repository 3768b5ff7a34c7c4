#pragma once
// Text lines from a file descriptor: the one reader of every JSON Lines input (record streams,
// transform records, actions, score streams, run logs).
//
// A line ends at '\n' (a '\r' before it is kept: JSON treats it as white space); the last line
// of an input may lack its '\n'. next() never reads past the line it returns beyond the bytes
// that one read(2) already handed over, so in a closed loop a tool answers line n before it
// waits for line n + 1 (man eq(7), CLOSED LOOP). A line longer than the limit is refused as
// soon as its first `max_bytes` + 1 bytes are seen: its rest is never held in memory.
// Not thread-safe; one reader per input.

#include <cstddef>
#include <memory>
#include <string>

#include "eq/io/bytes.hpp"

namespace eq::io {

class LineReader {
 public:
  // Opens `path` ("-" = standard input; `wait_for_writer` as in ByteInput::open); throws
  // eq::Error naming it when it cannot be opened.
  explicit LineReader(const std::string& path, bool wait_for_writer = true);
  explicit LineReader(std::unique_ptr<ByteInput> input);
  ~LineReader();
  LineReader(const LineReader&) = delete;
  LineReader& operator=(const LineReader&) = delete;

  // The next line, without its '\n', into `line`; false at the end of the input. Throws
  // eq::Error "'recs.jsonl' line 7 is longer than the limit of M bytes of JSON" (every user
  // reads JSON Lines) for a longer line, and when reading fails.
  bool next(std::string& line, std::size_t max_bytes);
  // True when next() would return without waiting: a whole line is buffered (or can be read
  // without blocking), or the input has ended. Never waits.
  bool ready();
  // True when a whole line that is not blank (not only spaces, tabs and CR) is buffered or can be
  // read without blocking; false at the end of the input with none. Never waits. (Unlike ready(),
  // the end of the input is not a line: a closed loop asks whether the next answer is already
  // there.)
  bool has_line();
  // Everything left in the input (the rest of a document), at most `max_bytes` bytes; throws
  // eq::Error naming the input when there is more.
  std::string rest(std::size_t max_bytes);
  // ByteInput::allow_interrupt and interrupt, for the thread that stops a run while another
  // waits in next().
  void allow_interrupt() { m_input->allow_interrupt(); }
  void interrupt() { m_input->interrupt(); }
  // How many lines next() has returned (the 1-based number of the last one).
  long line_number() const { return m_lines; }
  // "'path'" or "standard input".
  const std::string& name() const { return m_input->name(); }

 private:
  std::unique_ptr<ByteInput> m_input;
  long m_lines = 0;
};

}  // namespace eq::io
