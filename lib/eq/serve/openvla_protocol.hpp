#pragma once
// The request and answer mapping of the HTTP policy servers of OpenVLA (openvla/openvla,
// vla-scripts/deploy.py) and OpenVLA-OFT (moojink/openvla-oft, vla-scripts/deploy.py), both
// FastAPI apps with one route, POST /act, whose JSON bodies carry arrays as json-numpy objects
// (json_numpy.hpp):
//   openvla      request {"image": H x W x 3 uint8, "instruction": str, "unnorm_key": str?};
//                answer a 7-D action (a json-numpy float array);
//   openvla-oft  request: the observation itself, {"full_image", "wrist_image", "state",
//                "instruction", ...}; answer a list of actions (a chunk, 8 x 7 on LIBERO), each a
//                json-numpy array.
// Both servers also take the double-encoded form {"encoded": "<the request as a JSON string>"}
// and then answer a JSON string holding the answer; the proxy keeps the form it was sent.
// Both answer the JSON string "error" (status 200) when their handler fails.
//
// prepare() turns the request's camera image (`image_key`) into its canonical pose, turns each of
// `turn_keys` by the same element (a key the request lacks is skipped), passes every other member
// through in its order and encoding, and gives the body to send upstream. answer() decodes the
// server's answer, maps the action back with the step's record, encodes it as the server did
// (same dtypes and shapes) and fills the log entry. The schema sees the action as a document:
//   openvla      {"action": [a0, ..., a6]}
//   openvla-oft  {"actions": [[a0, ..., a6], ...]}   (the openvla-libero preset's form)
// and the log records those documents (the executed one as the client decodes it: float32
// values rounded as sent).

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "eq/serve/equivariant_step.hpp"
#include "eq/serve/protocol_error.hpp"
#include "eq/serve/step_log.hpp"

namespace eq::serve {

struct OpenvlaSettings {
  bool chunk = false;  // openvla-oft: the answer is a list of actions
  std::string image_key = "image";
  std::vector<std::string> turn_keys;
  std::string instruction_key = "instruction";
  std::size_t max_array_bytes = 64u << 20;
};

class OpenvlaStep {
 public:
  struct Prepared {
    std::string upstream_body;
    bool double_encoded = false;
    CanonicalView canonical;
    cv::Mat observation;
    std::optional<std::string> instruction;
  };

  OpenvlaStep(OpenvlaSettings settings, Canonicalizer& canonicalizer, const ActionMapper& mapper)
      : m_settings(std::move(settings)), m_canonicalizer(canonicalizer), m_mapper(mapper) {}

  // Throws ProtocolError (malformed or invalid).
  Prepared prepare(const std::string& body) const;
  // The body for the client; fills `entry`. Throws ProtocolError (upstream).
  std::string answer(const std::string& upstream_body, const Prepared& prepared,
                     StepEntry& entry) const;
  const OpenvlaSettings& settings() const { return m_settings; }

 private:
  OpenvlaSettings m_settings;
  Canonicalizer& m_canonicalizer;
  const ActionMapper& m_mapper;
};

}  // namespace eq::serve
