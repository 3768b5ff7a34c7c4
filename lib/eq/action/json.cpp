#include "eq/action/json.hpp"

#include "eq/error.hpp"

namespace eq::action {

std::string show(const Json& value) {
  constexpr std::size_t kLongest = 60;
  std::string text = dump_line(value);
  if (text.size() > kLongest) {
    text = text.substr(0, kLongest - 3) + "...";
  }
  return text;
}

Json parse_document(const std::string& text, const std::string& source) {
  try {
    return Json::parse(text);
  } catch (const Json::parse_error& e) {
    const std::string what = e.what();
    const auto pos = what.find("parse error");
    throw Error(source +
                " is not valid JSON: " + (pos == std::string::npos ? what : what.substr(pos)));
  }
}

std::string dump_line(const Json& value) {
  return value.dump(-1, ' ', false, Json::error_handler_t::replace);
}

}  // namespace eq::action
