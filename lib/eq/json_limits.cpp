#include "eq/json_limits.hpp"

#include <cerrno>
#include <cstring>

#include "eq/error.hpp"

namespace eq {
namespace {

[[noreturn]] void too_long(const std::string& source, const JsonLimits& limits) {
  throw Error(source + " is longer than the limit of " + std::to_string(limits.max_bytes) +
              " bytes of JSON");
}

void check_read(const std::istream& in, const std::string& source) {
  if (in.bad()) {
    throw Error("reading " + source + " failed: " + std::strerror(errno));
  }
}

}  // namespace

void check_json_limits(std::string_view text, const std::string& source, const JsonLimits& limits) {
  if (text.size() > limits.max_bytes) {
    too_long(source, limits);
  }
  std::size_t depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') {
        ++i;  // the escaped character cannot end the string
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > limits.max_depth) {
        throw Error(source + " nests arrays and objects deeper than " +
                    std::to_string(limits.max_depth) + " levels (at byte " + std::to_string(i + 1) +
                    ")");
      }
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
}

std::string read_json_text(std::istream& in, const std::string& source, const JsonLimits& limits) {
  std::string text;
  char buffer[1 << 16];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    const auto count = static_cast<std::size_t>(in.gcount());
    if (text.size() + count > limits.max_bytes) {
      too_long(source, limits);
    }
    text.append(buffer, count);
  }
  check_read(in, source);
  return text;
}

bool read_json_line(std::istream& in, std::string& line, const std::string& source,
                    const JsonLimits& limits) {
  line.clear();
  std::istream::sentry ok(in, true);
  if (!ok) {
    check_read(in, source);
    return false;
  }
  std::streambuf* buffer = in.rdbuf();
  for (bool first = true;; first = false) {
    const int c = buffer->sbumpc();
    if (c == std::char_traits<char>::eof()) {
      in.setstate(first ? std::ios::eofbit | std::ios::failbit : std::ios::eofbit);
      return !first;  // a last line without '\n' counts; nothing at all is the end
    }
    if (c == '\n') {
      return true;
    }
    if (line.size() == limits.max_bytes) {
      too_long(source, limits);
    }
    line.push_back(static_cast<char>(c));
  }
}

}  // namespace eq
