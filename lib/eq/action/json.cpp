#include "eq/action/json.hpp"

#include "eq/error.hpp"
#include "eq/json_limits.hpp"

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
  check_json_limits(text, source);
  try {
    return Json::parse(text);
  } catch (const Json::exception& e) {  // parse_error, or out_of_range for 1e999
    const std::string what = e.what();
    auto pos = what.find("parse error");
    if (pos == std::string::npos && what.find("] ") != std::string::npos) {
      pos = what.find("] ") + 2;
    }
    throw Error(source +
                " is not valid JSON: " + (pos == std::string::npos ? what : what.substr(pos)));
  }
}

std::string dump_line(const Json& value) {
  return value.dump(-1, ' ', false, Json::error_handler_t::replace);
}

}  // namespace eq::action
