#include "eq/serve/http_head.hpp"

#include <cctype>
#include <stdexcept>

namespace eq::serve {
namespace {

std::string_view http_trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) {
    s.remove_prefix(1);
  }
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) {
    s.remove_suffix(1);
  }
  return s;
}

}  // namespace

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) {
    return false;
  }
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) !=
        std::tolower(static_cast<unsigned char>(b[i]))) {
      return false;
    }
  }
  return true;
}

std::optional<std::string> HttpHead::field(std::string_view name) const {
  for (const auto& [key, value] : fields) {
    if (iequals(key, name)) {
      return value;
    }
  }
  return std::nullopt;
}

bool HttpHead::has_token(std::string_view name, std::string_view token) const {
  for (const auto& [key, value] : fields) {
    if (!iequals(key, name)) {
      continue;
    }
    std::string_view rest = value;
    while (!rest.empty()) {
      const std::size_t comma = rest.find(',');
      if (iequals(http_trim(rest.substr(0, comma)), token)) {
        return true;
      }
      if (comma == std::string_view::npos) {
        break;
      }
      rest.remove_prefix(comma + 1);
    }
  }
  return false;
}

std::size_t http_head_end(std::string_view bytes) {
  // CRLF CRLF, or a bare LF LF (tolerated, as most servers do).
  for (std::size_t i = 0; i + 1 < bytes.size(); ++i) {
    if (bytes[i] != '\n') {
      continue;
    }
    if (bytes[i + 1] == '\n') {
      return i + 2;
    }
    if (bytes[i + 1] == '\r' && i + 2 < bytes.size() && bytes[i + 2] == '\n') {
      return i + 3;
    }
  }
  return 0;
}

HttpHead parse_http_head(std::string_view head) {
  HttpHead out;
  bool first = true;
  while (!head.empty()) {
    const std::size_t eol = head.find('\n');
    std::string_view line = head.substr(0, eol);
    head.remove_prefix(eol == std::string_view::npos ? head.size() : eol + 1);
    if (!line.empty() && line.back() == '\r') {
      line.remove_suffix(1);
    }
    if (line.empty()) {
      if (first) {
        throw std::runtime_error("an HTTP message without a start line");
      }
      break;
    }
    if (first) {
      out.start_line = std::string(line);
      first = false;
      continue;
    }
    const std::size_t colon = line.find(':');
    if (colon == std::string_view::npos || colon == 0) {
      throw std::runtime_error("an HTTP header line without a name and a colon");
    }
    out.fields.emplace_back(std::string(http_trim(line.substr(0, colon))),
                            std::string(http_trim(line.substr(colon + 1))));
  }
  if (first) {
    throw std::runtime_error("an empty HTTP message");
  }
  return out;
}

RequestLine parse_request_line(const std::string& line) {
  const std::size_t a = line.find(' ');
  const std::size_t b = a == std::string::npos ? a : line.find(' ', a + 1);
  if (a == std::string::npos || b == std::string::npos || a == 0 || b == a + 1 ||
      line.compare(b + 1, 5, "HTTP/") != 0) {
    throw std::runtime_error("not an HTTP request line: " + line.substr(0, 80));
  }
  return {line.substr(0, a), line.substr(a + 1, b - a - 1), line.substr(b + 1)};
}

StatusLine parse_status_line(const std::string& line) {
  const std::size_t a = line.find(' ');
  if (line.rfind("HTTP/", 0) != 0 || a == std::string::npos || line.size() < a + 4) {
    throw std::runtime_error("not an HTTP status line: " + line.substr(0, 80));
  }
  StatusLine out;
  out.version = line.substr(0, a);
  for (std::size_t i = a + 1; i < a + 4; ++i) {
    if (!std::isdigit(static_cast<unsigned char>(line[i]))) {
      throw std::runtime_error("not an HTTP status line: " + line.substr(0, 80));
    }
    out.status = out.status * 10 + (line[i] - '0');
  }
  out.reason = line.size() > a + 5 ? line.substr(a + 5) : std::string();
  return out;
}

}  // namespace eq::serve
