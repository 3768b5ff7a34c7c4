#include "eq/action/document_reader.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "eq/error.hpp"
#include "eq/json_limits.hpp"

namespace eq::action {
namespace {

bool blank(const std::string& text) {
  return text.find_first_not_of(" \t\r\n") == std::string::npos;
}

}  // namespace

namespace {

std::unique_ptr<io::ByteInput> open_input(const std::string& path, const std::string& prefix,
                                          bool wait_for_writer) {
  try {
    return io::ByteInput::open(path, wait_for_writer);
  } catch (const Error& e) {
    // "cannot open 'x': reason" becomes "cannot open the transform 'x': reason".
    const std::string message = e.what();
    const std::string opening = "cannot open ";
    throw Error(message.rfind(opening, 0) == 0 ? opening + prefix + message.substr(opening.size())
                                               : message);
  }
}

}  // namespace

DocumentReader::DocumentReader(const std::string& path, const std::string& what,
                               bool wait_for_writer)
    : m_lines(open_input(path, what.empty() ? "" : what + " ", wait_for_writer)) {
  const std::string prefix = what.empty() ? "" : what + " ";
  m_name = path == "-" ? prefix + (what.empty() ? "standard input" : "on standard input")
                       : prefix + quote(path);
}

DocumentReader::~DocumentReader() = default;

std::optional<std::string> DocumentReader::next_line() {
  std::string text;
  try {
    while (m_lines.next(text, kMaxBytes)) {
      m_line = m_lines.line_number();
      if (!blank(text)) {
        return text;
      }
    }
  } catch (const Error& e) {
    // The reader names the input by its path; the messages name it as this reader does.
    std::string message = e.what();
    if (message.rfind(m_lines.name(), 0) == 0) {
      message = m_name + message.substr(m_lines.name().size());
    }
    throw Error(message);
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
  std::string rest;
  try {
    rest = m_lines.rest(kMaxBytes - std::min(kMaxBytes, text->size()));
  } catch (const Error&) {
    throw Error(m_name + " is longer than the limit of " + std::to_string(kMaxBytes) +
                " bytes of JSON");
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
