#pragma once
// Where a request keeps an image (eq-serve --image, --turn): a member path.
//
// A path that starts with "/" is a JSON Pointer (RFC 6901) into the request's nested maps
// ("/images/cam_high": openpi's ALOHA cameras; "~1" stands for "/" inside a key and "~0" for
// "~"); any other text is the name of one top-level member, slashes and all
// ("observation/image", openpi's LIBERO key, which as a pointer is "/observation~1image").

#include <string>
#include <vector>

namespace eq::serve {

struct MemberPath {
  std::vector<std::string> keys;  // from the top, unescaped
  std::string text;               // as the user wrote it

  // Throws eq::UsageError for an empty text, an empty key or a '~' not followed by 0 or 1.
  static MemberPath parse(const std::string& text);
  // The RFC 6901 pointer ("/images/cam_high", "/observation~1image").
  std::string pointer() const;
  // How messages and the log name it: a top-level key as it is ("observation/image"), a
  // nested member as its pointer ("/images/cam_high").
  std::string display() const;
  bool operator==(const MemberPath& other) const { return keys == other.keys; }
};

}  // namespace eq::serve
