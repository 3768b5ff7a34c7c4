#pragma once
// Reads actions (or transform records): one JSON document, or JSON Lines.
//
// If the whole input is one JSON document (pretty-printed over many lines or not), it is one
// document; otherwise it is JSON Lines, one document per line, blank lines skipped. The reader
// decides from the first non-blank line: if that line is a whole JSON document, the input is
// read as JSON Lines, one line at a time, so a stream is handled as it arrives; otherwise the
// rest of the input is read and parsed as one document. (These two readings agree: a whole
// document followed by anything but white space is not one JSON document.) Lines are read by
// io::LineReader: no line past the one returned is waited for, so a policy's actions are mapped
// as they arrive.

#include <memory>
#include <optional>
#include <string>

#include "eq/action/json.hpp"
#include "eq/io/line_reader.hpp"
#include "eq/json_limits.hpp"

namespace eq::action {

class DocumentReader {
 public:
  // Opens `path` ("-" = stdin). Messages name the input as "'path'" or "standard input", with
  // `what` in front when it is not empty ("the transform 'path'", "the transform on standard
  // input"). Throws eq::Error when the file cannot be opened.
  // `wait_for_writer` as in io::ByteInput::open.
  DocumentReader(const std::string& path, const std::string& what, bool wait_for_writer = true);
  ~DocumentReader();
  DocumentReader(const DocumentReader&) = delete;
  DocumentReader& operator=(const DocumentReader&) = delete;

  // The next document, or nothing at the end. Throws eq::Error naming the input (and the line
  // for JSON Lines) for text that is not JSON or a line longer than kMaxBytes.
  std::optional<Json> next();
  // Where the document last returned came from, for messages: "'a.jsonl' line 3" (JSON Lines)
  // or "'a.json'" (one document).
  std::string where() const;
  // The input's name in messages (see the constructor).
  const std::string& name() const { return m_name; }
  // True when next() would return without waiting for input (io::LineReader::ready).
  bool ready() { return m_mode == Mode::done || m_lines.ready(); }
  // True when the input is JSON Lines and its next document's line is already there (buffered or
  // readable without blocking; io::LineReader::has_line). Never waits.
  bool line_waiting() { return m_mode == Mode::lines && m_lines.has_line(); }
  // True once the input is known to be JSON Lines (after the first document).
  bool is_lines() const { return m_mode == Mode::lines; }
  // Reads the input as JSON Lines from the start (a first line that is not JSON is then an
  // error, not the start of a document read to the end: a stream in a closed loop never
  // ends). Call before the first next().
  void expect_lines() {
    if (m_mode == Mode::undecided)
      m_mode = Mode::lines;
  }

  static constexpr std::size_t kMaxBytes = kMaxJsonBytes;

 private:
  enum class Mode { undecided, lines, document, done };

  std::optional<std::string> next_line();

  io::LineReader m_lines;
  std::string m_name;
  Mode m_mode = Mode::undecided;
  long m_line = 0;
  long m_document_line = 0;
};

}  // namespace eq::action
