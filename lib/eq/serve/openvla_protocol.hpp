#pragma once
// The request and answer mapping of the HTTP policy servers of OpenVLA (openvla/openvla,
// vla-scripts/deploy.py) and OpenVLA-OFT (moojink/openvla-oft, vla-scripts/deploy.py), both
// FastAPI apps with one route, POST /act, whose handler takes `payload: Dict[str, Any]` and
// whose JSON bodies carry arrays as json-numpy objects (json_numpy.hpp):
//   openvla      request {"image": H x W x 3 uint8, "instruction": str, "unnorm_key": str?};
//                answer one 7-D float64 action, already un-normalised (predict_action);
//   openvla-oft  request: the observation itself, {"full_image", "wrist_image" (ALOHA:
//                "left_wrist_image", "right_wrist_image"), "state", "instruction", ...};
//                answer a list of float64 actions, already un-normalised: LIBERO 8 x 7,
//                ALOHA 25 x 14, Bridge 5 x 7.
// Both servers also take the double-encoded form {"encoded": "<the request as a JSON string>"}
// and then answer a JSON string holding the answer; the proxy keeps the form it was sent.
// Both answer the JSON string "error" (status 200) when their handler fails.
//
// prepare() reads the body as FastAPI does before the handler (a JSON object, json-numpy
// arrays), turns the camera image (`image`: a member path, member_path.hpp; H x W x C or
// C x H x W, `layout`) into its canonical pose, turns each of `turn` by the same element (a
// member the request lacks is skipped), passes every other member through as it came, and gives
// the body to send upstream. answer() decodes the server's answer, maps the action back with
// the step's record, encodes it as the server did (same dtypes, "<f8" stays float64, and
// shapes) and fills the log entry. The schema sees the action as a document:
//   openvla      {"action": [a0, ..., a6]}
//   openvla-oft  {"actions": [[a0, ..., a6], ...]}   (the libero preset's form)
// and the log records those documents (the executed one as the client decodes it).
// Errors are ProtocolError (protocol_error.hpp), of the kind that says how the front answers.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "eq/serve/equivariant_step.hpp"
#include "eq/serve/member_path.hpp"
#include "eq/serve/protocol_error.hpp"
#include "eq/serve/step_log.hpp"

namespace eq::serve {

struct OpenvlaSettings {
  bool chunk = false;  // openvla-oft: the answer is a list of actions
  MemberPath image = MemberPath::parse("image");
  std::vector<MemberPath> turn;
  MemberPath instruction = MemberPath::parse("instruction");
  ImageLayout layout = ImageLayout::detect;
  std::size_t max_array_bytes = 64u << 20;
};

class OpenvlaStep {
 public:
  struct Prepared {
    std::string upstream_body;
    bool double_encoded = false;
    CanonicalView canonical;
    cv::Mat observation;
    ImageLayout layout = ImageLayout::hwc;
    std::optional<std::string> instruction;
  };

  OpenvlaStep(OpenvlaSettings settings, Canonicalizer& canonicalizer, const ActionMapper& mapper)
      : m_settings(std::move(settings)), m_canonicalizer(canonicalizer), m_mapper(mapper) {}

  // `content_type` is the request's Content-Type (empty when it had none). Throws
  // ProtocolError (malformed, undecodable or invalid).
  Prepared prepare(const std::string& body, const std::string& content_type) const;
  // The body for the client; fills `entry`. Throws ProtocolError: upstream (not an action of
  // the schema), or relayed (the server answered "error": its answer goes to the client as it
  // is).
  std::string answer(const std::string& upstream_body, const Prepared& prepared,
                     StepEntry& entry) const;
  const OpenvlaSettings& settings() const { return m_settings; }

 private:
  OpenvlaSettings m_settings;
  Canonicalizer& m_canonicalizer;
  const ActionMapper& m_mapper;
  mutable LayoutNotes m_notes;
};

}  // namespace eq::serve
