#include "eq/jsonl.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iostream>

#include "eq/error.hpp"
#include "eq/json_limits.hpp"
#include "eq/record.hpp"

namespace eq {

JsonLinesReader::JsonLinesReader(const std::string& path) {
  if (path == "-") {
    m_in = &std::cin;
    m_name = "standard input";
  } else {
    m_file = std::make_unique<std::ifstream>(path, std::ios::binary);
    if (!*m_file)
      throw Error("cannot open " + quote(path) + ": " + std::strerror(errno));
    m_in = m_file.get();
    m_name = quote(path);
  }
}

JsonLinesReader::~JsonLinesReader() = default;

std::optional<nlohmann::json> JsonLinesReader::next() {
  std::string text;
  while (read_json_line(*m_in, text, m_name + " line " + std::to_string(m_line + 1),
                        {kMaxJsonDepth, kMaxLineBytes})) {
    ++m_line;
    if (text.find_first_not_of(" \t\r") == std::string::npos)
      continue;
    return parse_json(text, m_name + " line " + std::to_string(m_line));
  }
  if (m_in->bad())
    throw Error("reading " + m_name + " failed: " + std::strerror(errno));
  return std::nullopt;
}

void write_json_line(const nlohmann::json& value, std::FILE* out) {
  std::string line = value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  line += '\n';
  if (std::fwrite(line.data(), 1, line.size(), out) != line.size()) {
    throw Error(std::string("writing output failed: ") + std::strerror(errno));
  }
}

}  // namespace eq
