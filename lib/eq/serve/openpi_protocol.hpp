#pragma once
// The request and answer mapping of openpi's websocket policy server (Physical-Intelligence/
// openpi, src/openpi/serving/websocket_policy_server.py; the client is packages/openpi-client,
// websocket_client_policy.py) and of the servers that speak its protocol (vLLM-Omni's
// /v1/realtime/robot/openpi). Every message is msgpack-numpy (msgpack_numpy.hpp): the server's
// first message is a metadata map (passed to the client unchanged, by the relay); then each
// request is a map of observation keys (LIBERO: "observation/image", "observation/wrist_image",
// "observation/state", "prompt"; ALOHA: {"images": {"cam_high": 3 x 224 x 224, ...}, "state",
// "prompt"}) and each answer a map with "actions" (a chunk: H x D), "policy_timing" and
// "server_timing" (openpi), or the chunk itself as one array (vLLM-Omni).
//
// prepare() turns the camera image (`image`: a member path, member_path.hpp; H x W x C or
// C x H x W, `layout`) into its canonical pose and each of `turn` by the same element, every
// other member copied byte for byte. A request that is not a msgpack map, or holds no image at
// all (no uint8 array of 2 or 3 axes anywhere: vLLM-Omni's {"endpoint": "reset"}, episode
// markers), is passed through untouched and its answer returned untouched (not logged): the
// server answers it as it does. answer() maps the answer through the schema, which sees it as
// JSON ({"actions": [[...], ...], "policy_timing": {...}, "server_timing": {...}}; a bare
// array as {"actions": [[...], ...]}), and packs it again in its own types (float32 stays
// float32, "<f8" float64); vLLM-Omni's error answer {"type": "error", "message": ...} is
// relayed as it is.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "eq/serve/equivariant_step.hpp"
#include "eq/serve/member_path.hpp"
#include "eq/serve/protocol_error.hpp"
#include "eq/serve/step_log.hpp"

namespace eq::serve {

struct OpenpiSettings {
  MemberPath image = MemberPath::parse("observation/image");
  std::vector<MemberPath> turn;
  MemberPath instruction = MemberPath::parse("prompt");
  ImageLayout layout = ImageLayout::detect;
  std::size_t max_array_bytes = 64u << 20;
};

class OpenpiStep {
 public:
  struct Prepared {
    std::string upstream_message;
    bool passthrough = false;  // forwarded untouched, answer untouched, not logged
    CanonicalView canonical;
    cv::Mat observation;
    ImageLayout layout = ImageLayout::hwc;
    std::optional<std::string> instruction;
    double prepare_ms = 0.0;  // prepare()'s own time, for the log's proxy_ms
  };

  OpenpiStep(OpenpiSettings settings, Canonicalizer& canonicalizer, const ActionMapper& mapper)
      : m_settings(std::move(settings)), m_canonicalizer(canonicalizer), m_mapper(mapper) {}

  // Throws ProtocolError (invalid: images, but none at `image`; an image the proxy cannot read).
  Prepared prepare(std::string_view message) const;
  // The message for the client; fills `entry`. Throws ProtocolError: upstream (not an action
  // of the schema), relayed (the server's own error answer).
  std::string answer(std::string_view upstream_message, const Prepared& prepared,
                     StepEntry& entry) const;

 private:
  OpenpiSettings m_settings;
  Canonicalizer& m_canonicalizer;
  const ActionMapper& m_mapper;
  mutable LayoutNotes m_notes;
};

}  // namespace eq::serve
