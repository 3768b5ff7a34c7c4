#include "eq/action/document_reader.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iostream>
#include <iterator>

#include "eq/error.hpp"
#include "eq/json_limits.hpp"

namespace eq::action {
namespace {

bool blank(const std::string& text) {
  return text.find_first_not_of(" \t\r\n") == std::string::npos;
}

}  // namespace

DocumentReader::DocumentReader(const std::string& path, const std::string& what) {
  const std::string prefix = what.empty() ? "" : what + " ";
  if (path == "-") {
    m_in = &std::cin;
    m_name = prefix + (what.empty() ? "standard input" : "on standard input");
  } else {
    m_file = std::make_unique<std::ifstream>(path, std::ios::binary);
    if (!*m_file) {
      throw Error("cannot open " + prefix + quote(path) + ": " + std::strerror(errno));
    }
    m_in = m_file.get();
    m_name = prefix + quote(path);
  }
}

DocumentReader::~DocumentReader() = default;

std::optional<std::string> DocumentReader::next_line() {
  std::string text;
  while (read_json_line(*m_in, text, m_name + " line " + std::to_string(m_line + 1),
                        {kMaxJsonDepth, kMaxBytes})) {
    ++m_line;
    if (!blank(text)) {
      return text;
    }
  }
  if (m_in->bad()) {
    throw Error("reading " + m_name + " failed: " + std::strerror(errno));
  }
  return std::nullopt;
}

std::optional<Json> DocumentReader::next() {
  if (m_mode == Mode::done) {
    return std::nullopt;
  }
  std::optional<std::string> text = next_line();
  if (!text) {
    m_mode = Mode::done;
    return std::nullopt;
  }
  m_document_line = m_line;
  if (m_mode == Mode::lines) {
    return parse_document(*text, m_name + " line " + std::to_string(m_line));
  }
  check_json_limits(*text, m_name + " line " + std::to_string(m_line));
  Json first = Json::parse(*text, nullptr, false);
  if (!first.is_discarded()) {
    m_mode = Mode::lines;
    return first;
  }
  m_mode = Mode::document;
  const std::string rest =
      read_json_text(*m_in, m_name, {kMaxJsonDepth, kMaxBytes - std::min(kMaxBytes, text->size())});
  if (text->size() + rest.size() > kMaxBytes) {
    throw Error(m_name + " is longer than " + std::to_string(kMaxBytes) + " bytes");
  }
  // Blank lines in front keep the parser's line numbers those of the input.
  Json document = parse_document(
      std::string(static_cast<std::size_t>(m_line - 1), '\n') + *text + "\n" + rest, m_name);
  m_mode = Mode::done;
  return document;
}

std::string DocumentReader::where() const {
  if (m_mode == Mode::lines) {
    return m_name + " line " + std::to_string(m_document_line);
  }
  return m_name;
}

}  // namespace eq::action
