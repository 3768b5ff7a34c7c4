#include "eq/jsonl.hpp"

#include <cerrno>
#include <cstring>

#include "eq/error.hpp"
#include "eq/json_limits.hpp"
#include "eq/record.hpp"

namespace eq {

JsonLinesReader::JsonLinesReader(const std::string& path) : m_lines(path) {}

JsonLinesReader::~JsonLinesReader() = default;

std::optional<nlohmann::json> JsonLinesReader::next() {
  while (m_lines.next(m_text, kMaxLineBytes)) {
    m_line = m_lines.line_number();
    if (m_text.find_first_not_of(" \t\r") == std::string::npos)
      continue;
    return parse_json(m_text, name() + " line " + std::to_string(m_line));
  }
  return std::nullopt;
}

void write_json_line(const nlohmann::json& value, std::FILE* out) {
  std::string line = value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  line += '\n';
  if (std::fwrite(line.data(), 1, line.size(), out) != line.size() || std::fflush(out) != 0) {
    throw Error(std::string("writing output failed: ") + std::strerror(errno));
  }
}

}  // namespace eq
