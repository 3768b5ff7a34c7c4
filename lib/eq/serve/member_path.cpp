#include "eq/serve/member_path.hpp"

#include "eq/action/pointer.hpp"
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
  action::Pointer pointer;
  try {
    pointer = action::Pointer::parse(text);
  } catch (const UsageError&) {
    throw;
  } catch (const Error& e) {
    throw UsageError(e.what());
  }
  for (const auto& token : pointer.tokens()) {
    if (token.text.empty()) {
      throw UsageError("the JSON Pointer " + quote(text) + " has an empty key");
    }
    path.keys.push_back(token.text);  // "*" is a key here, not a wildcard
  }
  return path;
}

std::string MemberPath::pointer() const {
  action::Pointer out;
  for (const auto& key : keys) {
    out = out.child(key);
  }
  return out.to_string();
}

std::string MemberPath::display() const {
  if (keys.size() == 1 && !keys[0].empty() && keys[0][0] != '/') {
    return keys[0];
  }
  return pointer();
}

}  // namespace eq::serve
