#include "eq/serve/member_path.hpp"

#include "eq/diagnostics.hpp"
#include "eq/error.hpp"

namespace eq::serve {

MemberPath MemberPath::parse(const std::string& text) {
  MemberPath path;
  path.text = text;
  if (text.empty()) {
    throw UsageError("an empty member name (give a key, or a JSON Pointer starting with /)");
  }
  if (text[0] != '/') {
    path.keys.push_back(text);
    return path;
  }
  std::string key;
  for (std::size_t i = 1; i <= text.size(); ++i) {
    if (i == text.size() || text[i] == '/') {
      if (key.empty()) {
        throw UsageError("the JSON Pointer " + quote(text) + " has an empty key");
      }
      path.keys.push_back(key);
      key.clear();
      continue;
    }
    if (text[i] == '~') {
      if (i + 1 >= text.size() || (text[i + 1] != '0' && text[i + 1] != '1')) {
        throw UsageError("the JSON Pointer " + quote(text) +
                         " has a '~' not followed by 0 or 1 (~1 is '/', ~0 is '~')");
      }
      key += text[i + 1] == '1' ? '/' : '~';
      ++i;
      continue;
    }
    key += text[i];
  }
  return path;
}

std::string MemberPath::pointer() const {
  std::string out;
  for (const auto& key : keys) {
    out += '/';
    for (const char c : key) {
      if (c == '~') {
        out += "~0";
      } else if (c == '/') {
        out += "~1";
      } else {
        out += c;
      }
    }
  }
  return out;
}

std::string MemberPath::display() const {
  if (keys.size() == 1 && !keys[0].empty() && keys[0][0] != '/') {
    return keys[0];
  }
  return pointer();
}

}  // namespace eq::serve
