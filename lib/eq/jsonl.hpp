#pragma once
// JSON Lines: one JSON document per line (conventions section 6).
//
// JsonLinesReader reads a file or stdin ("-") line by line with bounded memory (io::LineReader:
// a line is refused before more than kMaxLineBytes of it are held, and no line past the one
// returned is waited for); blank lines are skipped. JSON documents are written one per line
// with write_json_line, whole and flushed, or not at all.

#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "eq/io/line_reader.hpp"
#include "eq/json_limits.hpp"

namespace eq {

class JsonLinesReader {
 public:
  // Opens `path` ("-" = stdin); throws eq::Error when it cannot be opened.
  explicit JsonLinesReader(const std::string& path);
  ~JsonLinesReader();
  JsonLinesReader(const JsonLinesReader&) = delete;
  JsonLinesReader& operator=(const JsonLinesReader&) = delete;

  // The next document, or nothing at the end. Throws eq::Error naming the file and the line
  // for a line that is not valid JSON or is longer than kMaxLineBytes.
  std::optional<nlohmann::json> next();
  // Line number of the document last returned (1-based).
  long line() const { return m_line; }
  // "'path'" or "standard input", for messages.
  const std::string& name() const { return m_lines.name(); }
  // True when next() would return without waiting (io::LineReader::ready).
  bool ready() { return m_lines.ready(); }

  static constexpr std::size_t kMaxLineBytes = kMaxJsonBytes;

 private:
  io::LineReader m_lines;
  std::string m_text;
  long m_line = 0;
};

// Writes `value` as one line on `out` (compact, followed by '\n') and flushes it: a reader in a
// closed loop waits for each line. Throws eq::Error when the write fails.
void write_json_line(const nlohmann::json& value, std::FILE* out = stdout);

}  // namespace eq
