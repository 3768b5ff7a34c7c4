#include "eq/io/line_reader.hpp"

#include <cstring>
#include <string_view>

#include "eq/error.hpp"

namespace eq::io {
namespace {

const unsigned char* find_newline(const ByteInput& input) {
  return static_cast<const unsigned char*>(std::memchr(input.data(), '\n', input.available()));
}

std::string too_long(const std::string& name, long line, std::size_t max_bytes) {
  return name + " line " + std::to_string(line) + " is longer than the limit of " +
         std::to_string(max_bytes) + " bytes of JSON";
}

}  // namespace

LineReader::LineReader(const std::string& path, bool wait_for_writer)
    : m_input(ByteInput::open(path, wait_for_writer)) {}

LineReader::LineReader(std::unique_ptr<ByteInput> input) : m_input(std::move(input)) {}

LineReader::~LineReader() = default;

bool LineReader::next(std::string& line, std::size_t max_bytes) {
  line.clear();
  bool any = false;
  for (;;) {
    if (m_input->available() == 0 && m_input->want(1) == 0) {
      if (!any) {
        return false;
      }
      ++m_lines;  // a last line without its '\n'
      return true;
    }
    any = true;
    const unsigned char* data = m_input->data();
    const unsigned char* newline = find_newline(*m_input);
    const std::size_t length = newline ? std::size_t(newline - data) : m_input->available();
    if (line.size() + length > max_bytes) {
      throw Error(too_long(name(), m_lines + 1, max_bytes));
    }
    line.append(reinterpret_cast<const char*>(data), length);
    m_input->consume(newline ? length + 1 : length);
    if (newline) {
      ++m_lines;
      return true;
    }
  }
}

bool LineReader::ready() {
  for (;;) {
    if (find_newline(*m_input) || m_input->ended()) {
      return true;
    }
    if (m_input->read_ready() == 0) {
      return m_input->ended();
    }
  }
}

bool LineReader::has_line() {
  while (m_input->read_ready() > 0)
    continue;  // take in what is there without waiting (never more than the buffer holds)
  const auto* data = reinterpret_cast<const char*>(m_input->data());
  const std::string_view buffered(data, m_input->available());
  std::size_t begin = 0;
  while (begin < buffered.size()) {
    const std::size_t newline = buffered.find('\n', begin);
    if (newline == std::string_view::npos && !m_input->ended()) {
      return false;  // a line still being written
    }
    const std::string_view line =
        buffered.substr(begin, newline == std::string_view::npos ? newline : newline - begin);
    if (line.find_first_not_of(" \t\r") != std::string_view::npos) {
      return true;
    }
    if (newline == std::string_view::npos) {
      return false;
    }
    begin = newline + 1;
  }
  return false;
}

std::string LineReader::rest(std::size_t max_bytes) {
  ByteBuffer bytes;
  m_input->read_to_end(bytes, max_bytes, name());
  return std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size());
}

}  // namespace eq::io
