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

namespace {

// nlohmann's message from "parse error ..." on, or after its "[json.exception...] " tag.
std::string json_parse_problem(const std::string& what) {
  auto pos = what.find("parse error");
  if (pos == std::string::npos && what.find("] ") != std::string::npos)
    pos = what.find("] ") + 2;
  return pos == std::string::npos ? what : what.substr(pos);
}

template <class Json>
Json parse_checked(std::string_view text, const std::string& source) {
  check_json_limits(text, source);
  try {
    return Json::parse(text);
  } catch (const typename Json::exception& e) {  // parse_error, or out_of_range for 1e999
    throw Error(source + " is not valid JSON: " + json_parse_problem(e.what()));
  }
}

}  // namespace

nlohmann::json parse_json_document(std::string_view text, const std::string& source) {
  return parse_checked<nlohmann::json>(text, source);
}

nlohmann::ordered_json parse_ordered_json_document(std::string_view text,
                                                   const std::string& source) {
  return parse_checked<nlohmann::ordered_json>(text, source);
}

}  // namespace eq
