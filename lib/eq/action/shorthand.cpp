#include "eq/action/shorthand.hpp"

#include <vector>

#include "eq/error.hpp"
#include "eq/json_limits.hpp"

namespace eq::action {
namespace {

// Splits at commas that are not inside brackets, braces or a quoted string.
std::vector<std::string> split_items(const std::string& text) {
  std::vector<std::string> items(1);
  int depth = 0;
  bool quoted = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '\\' && i + 1 < text.size()) {
        items.back() += c;
        items.back() += text[++i];
        continue;
      }
      quoted = c != '"';
    } else if (c == '"') {
      quoted = true;
    } else if (c == '[' || c == '{') {
      ++depth;
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    } else if (c == ',' && depth == 0) {
      items.emplace_back();
      continue;
    }
    items.back() += c;
  }
  return items;
}

}  // namespace

Json parse_shorthand(const std::string& shorthand) {
  const std::string where = "the field " + quote(shorthand);
  const auto equals = shorthand.find('=');
  if (equals == std::string::npos) {
    throw Error(where + " must be POINTER=TYPE[,key=value...], e.g. /pick=pixel_point");
  }
  const std::vector<std::string> items = split_items(shorthand.substr(equals + 1));
  if (items[0].empty()) {
    throw Error(where + " has no type after '='");
  }
  Json field = Json::object();
  field["path"] = shorthand.substr(0, equals);
  field["type"] = items[0];
  for (std::size_t i = 1; i < items.size(); ++i) {
    const auto eq = items[i].find('=');
    if (eq == std::string::npos || eq == 0) {
      throw Error(where + ": " + quote(items[i]) + " must be key=value");
    }
    const std::string key = items[i].substr(0, eq);
    const std::string text = items[i].substr(eq + 1);
    if (field.contains(key)) {
      throw Error(where + " gives \"" + key + "\" twice");
    }
    check_json_limits(text, where);
    Json value = Json::parse(text, nullptr, false);
    field[key] = value.is_discarded() ? Json(text) : value;
  }
  return field;
}

}  // namespace eq::action
