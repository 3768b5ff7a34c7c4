#pragma once
// What can go wrong with one proxied request, so that each front answers in its protocol's own
// error form (man eq-serve(1), ERRORS):
//   malformed  the request is not what the protocol carries at all (not JSON or not an object;
//              for openpi not msgpack or not a map): FastAPI's 422 for the HTTP protocols;
//   invalid    the request is well-formed but a member is missing or of the wrong type (no
//              camera image, an image that is not uint8 H x W x C, a bad json-numpy array):
//              what the real server answers when its handler throws;
//   upstream   the server is down, did not answer within the timeout, answered an error, or
//              answered something that is not an action of the schema.
// The message names the bad value; it goes to stderr and, where the protocol has room for it,
// to the client.

#include "eq/error.hpp"

namespace eq::serve {

class ProtocolError : public Error {
 public:
  enum class Kind { malformed, invalid, upstream };
  ProtocolError(Kind kind, const std::string& message) : Error(message), m_kind(kind) {}
  Kind kind() const { return m_kind; }

 private:
  Kind m_kind;
};

}  // namespace eq::serve
