#include "eq/action/pointer.hpp"

#include "eq/error.hpp"

namespace eq::action {
namespace {

std::string escape(const std::string& token) {
  std::string out;
  for (char c : token) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

// The array index a token names, or -1: decimal digits without leading zeros.
long long array_index(const std::string& token) {
  if (token.empty() || token.size() > 15 || (token.size() > 1 && token[0] == '0')) {
    return -1;
  }
  long long index = 0;
  for (char c : token) {
    if (c < '0' || c > '9') {
      return -1;
    }
    index = index * 10 + (c - '0');
  }
  return index;
}

std::string describe_container(const Json& value) {
  if (value.is_array()) {
    return "an array of " + std::to_string(value.size()) +
           (value.size() == 1 ? " element" : " elements");
  }
  if (value.is_object()) {
    return "an object";
  }
  return show(value);
}

struct Walk {
  const std::vector<Pointer::Token>& tokens;
  const std::string& what;

  // The pattern with its first `done` tokens replaced by the concrete path taken so far.
  std::string path_text(const Pointer& here, std::size_t done) const {
    std::string text = here.to_string();
    for (std::size_t i = done; i < tokens.size(); ++i) {
      text += "/" + (tokens[i].wildcard ? std::string("*") : escape(tokens[i].text));
    }
    return text;
  }

  [[noreturn]] void missing(const Pointer& here, std::size_t done, const Json& value) const {
    std::string message = what + " has no " + path_text(here, done);
    if (!value.is_object()) {
      const std::string at = here.tokens().empty() ? std::string("it") : here.to_string();
      message += " (" + at + " is " + describe_container(value) + ")";
    }
    throw Error(message);
  }

  // The member or element `token` of `value`, or a throw.
  template <typename J>
  J& step(J& value, const Pointer& here, std::size_t done) const {
    const std::string& token = tokens[done].text;
    if (value.is_object()) {
      auto it = value.find(token);
      if (it == value.end()) {
        missing(here, done, value);
      }
      return *it;
    }
    if (value.is_array()) {
      const long long index = array_index(token);
      if (index < 0 || index >= static_cast<long long>(value.size())) {
        missing(here, done, value);
      }
      return value[static_cast<std::size_t>(index)];
    }
    missing(here, done, value);
  }

  void expand(const Json& value, const Pointer& here, std::size_t done,
              std::vector<Pointer>& out) const {
    if (done == tokens.size()) {
      out.push_back(here);
      return;
    }
    if (!tokens[done].wildcard) {
      expand(step(value, here, done), here.child(tokens[done].text), done + 1, out);
    } else if (value.is_object()) {
      for (const auto& [key, member] : value.items()) {
        expand(member, here.child(key), done + 1, out);
      }
    } else if (value.is_array()) {
      for (std::size_t i = 0; i < value.size(); ++i) {
        expand(value[i], here.child(std::to_string(i)), done + 1, out);
      }
    } else {
      missing(here, done, value);
    }
  }
};

template <typename J>
J& get_in(J& document, const std::vector<Pointer::Token>& tokens, const std::string& what) {
  for (const auto& token : tokens) {
    if (token.wildcard) {
      throw Error("a pointer with '*' names many values; expand it first");
    }
  }
  const Walk walk{tokens, what};
  Pointer here;
  J* value = &document;
  for (std::size_t done = 0; done < tokens.size(); ++done) {
    value = &walk.step(*value, here, done);
    here = here.child(tokens[done].text);
  }
  return *value;
}

}  // namespace

Pointer Pointer::parse(const std::string& text) {
  Pointer pointer;
  if (text.empty()) {
    return pointer;
  }
  if (text[0] != '/') {
    throw Error("the pointer " + quote(text) + " must start with '/' (did you mean " +
                quote("/" + text) + "?)");
  }
  Token token;
  for (std::size_t i = 1; i <= text.size(); ++i) {
    if (i == text.size() || text[i] == '/') {
      token.wildcard = token.text == "*";
      pointer.m_tokens.push_back(token);
      token = Token();
    } else if (text[i] == '~') {
      if (i + 1 >= text.size() || (text[i + 1] != '0' && text[i + 1] != '1')) {
        throw Error("the pointer " + quote(text) +
                    " has a '~' not followed by '0' or '1' (write '~0' for '~' and '~1' for '/')");
      }
      token.text += text[++i] == '0' ? '~' : '/';
    } else {
      token.text += text[i];
    }
  }
  return pointer;
}

bool Pointer::has_wildcard() const {
  for (const auto& token : m_tokens) {
    if (token.wildcard) {
      return true;
    }
  }
  return false;
}

std::string Pointer::to_string() const {
  std::string text;
  for (const auto& token : m_tokens) {
    text += "/" + (token.wildcard ? "*" : escape(token.text));
  }
  return text;
}

Pointer Pointer::child(const std::string& token) const {
  Pointer pointer = *this;
  pointer.m_tokens.push_back({token, false});
  return pointer;
}

std::vector<Pointer> Pointer::expand(const Json& document, const std::string& what) const {
  std::vector<Pointer> out;
  Walk{m_tokens, what}.expand(document, Pointer(), 0, out);
  return out;
}

const Json& Pointer::get(const Json& document, const std::string& what) const {
  return get_in(document, m_tokens, what);
}

Json& Pointer::get(Json& document, const std::string& what) const {
  return get_in(document, m_tokens, what);
}

}  // namespace eq::action
