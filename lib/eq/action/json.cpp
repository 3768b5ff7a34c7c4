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
  return parse_ordered_json_document(text, source);
}

std::string dump_line(const Json& value) {
  return value.dump(-1, ' ', false, Json::error_handler_t::replace);
}

}  // namespace eq::action
