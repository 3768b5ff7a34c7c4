#pragma once
// What can go wrong with one proxied request, so that each front answers in its protocol's own
// error form (man eq-serve(1), ERRORS, lists each case with the real server's answer):
//   malformed    the body is not what FastAPI parses at all (not JSON, not an object, empty, not
//                of a JSON media type): FastAPI's 422 with its detail list, carried in body();
//   undecodable  a json-numpy array the proxy needs that json-numpy itself cannot decode:
//                FastAPI's 400 {"detail": "There was an error parsing the body"};
//   invalid      the request is well-formed but the handler would fail on it (no camera image,
//                an image that is not uint8, a layout that cannot be read): the servers'
//                answer for a failing handler, 200 "error"; openpi: a text message and 1011;
//   upstream     the server is down, did not answer within the timeout, or answered something
//                that is not an action of the schema: what a gateway answers (502, 504);
//   relayed      the server answered its own failure ("error", a status other than 200,
//                vLLM-Omni's {"type": "error"}): passed to the client as it is, not logged.
// The message names the bad value; it goes to stderr and, where the protocol has room for it,
// to the client.

#include <string>

#include "eq/error.hpp"

namespace eq::serve {

class ProtocolError : public Error {
 public:
  enum class Kind { malformed, undecodable, invalid, upstream, relayed };
  ProtocolError(Kind kind, const std::string& message, std::string body = {})
      : Error(message), m_kind(kind), m_body(std::move(body)) {}
  Kind kind() const { return m_kind; }
  // The answer's body when the kind calls for a particular one (malformed: FastAPI's detail).
  const std::string& body() const { return m_body; }

 private:
  Kind m_kind;
  std::string m_body;
};

}  // namespace eq::serve
