#pragma once
// JSON Lines: one JSON document per line (conventions section 6).
//
// JsonLinesReader reads a file or stdin ("-") line by line with bounded memory; blank lines are
// skipped. JSON documents are written one per line with write_json_line, whole or not at all.

#include <cstdio>
#include <istream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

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
  const std::string& name() const { return m_name; }

  static constexpr std::size_t kMaxLineBytes = 64u << 20;

 private:
  std::istream* m_in;
  std::unique_ptr<std::istream> m_file;
  std::string m_name;
  long m_line = 0;
};

// Writes `value` as one line on stdout (compact, followed by '\n'). Throws eq::Error when the
// write fails.
void write_json_line(const nlohmann::json& value, std::FILE* out = stdout);

}  // namespace eq
