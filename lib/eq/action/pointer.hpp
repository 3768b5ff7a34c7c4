#pragma once
// JSON Pointers (RFC 6901) with "*" wildcards: how a schema names the fields of an action.
//
// A pointer is "" (the whole document) or a sequence of "/token". Inside a token "~1" stands for
// "/" and "~0" for "~". The token "*" is a wildcard: it matches every element of an array and
// every member of an object, in document order (so a member literally named "*" can be reached
// only through a wildcard). An array element is named by its decimal index without leading
// zeros; RFC 6901's "-" (past the end) names nothing.
//
// expand() turns a pointer into the concrete pointers it names in one document. A token that
// names nothing (a missing member, an index past the end, a step into a number) is an error, as
// a schema field must exist in every action; a wildcard over an empty array names nothing and
// is not an error.

#include <string>
#include <vector>

#include "eq/action/json.hpp"

namespace eq::action {

class Pointer {
 public:
  struct Token {
    std::string text;  // unescaped
    bool wildcard = false;
    bool operator==(const Token&) const = default;
  };

  Pointer() = default;
  // Throws eq::Error naming the text when it is neither "" nor starts with '/', or when a '~'
  // is not followed by '0' or '1'.
  static Pointer parse(const std::string& text);

  const std::vector<Token>& tokens() const { return m_tokens; }
  bool has_wildcard() const;
  // The escaped text, as parse() reads it.
  std::string to_string() const;
  // This pointer with one more (literal) token.
  Pointer child(const std::string& token) const;

  // The concrete pointers this one names in `document`, in document order. Throws eq::Error
  // "WHAT has no /steps/2/xy (...)" when a token names nothing; `what` is "the action" unless
  // the caller says otherwise.
  std::vector<Pointer> expand(const Json& document, const std::string& what = "the action") const;
  // The value a concrete pointer names; throws like expand().
  const Json& get(const Json& document, const std::string& what = "the action") const;
  Json& get(Json& document, const std::string& what = "the action") const;

  bool operator==(const Pointer&) const = default;

 private:
  std::vector<Token> m_tokens;
};

}  // namespace eq::action
