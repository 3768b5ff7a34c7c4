#pragma once
// The request and answer mapping of openpi's websocket policy server (Physical-Intelligence/
// openpi, src/openpi/serving/websocket_policy_server.py; the client is packages/openpi-client,
// websocket_client_policy.py). Every message is msgpack-numpy (msgpack_numpy.hpp): the server's
// first message is a metadata map (passed to the client unchanged); then each request is a map
// of observation keys (LIBERO: "observation/image", "observation/wrist_image",
// "observation/state", "prompt") and each answer a map with "actions" (a chunk, 50 x 7 for pi0)
// and "server_timing".
//
// prepare() turns the camera image (`image_key`, H x W x C uint8) into its canonical pose and
// each of `turn_keys` by the same element, every other member copied as it came; a request with
// a "__ctrl__" member (episode markers of some openpi versions) is forwarded untouched and its
// answer returned untouched. answer() maps the answer map through the schema (which sees it as
// JSON: {"actions": [[...], ...], "server_timing": {...}}) and packs it again in its own types.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "eq/serve/equivariant_step.hpp"
#include "eq/serve/protocol_error.hpp"
#include "eq/serve/step_log.hpp"

namespace eq::serve {

struct OpenpiSettings {
  std::string image_key = "observation/image";
  std::vector<std::string> turn_keys;
  std::string instruction_key = "prompt";
  std::size_t max_array_bytes = 64u << 20;
};

class OpenpiStep {
 public:
  struct Prepared {
    std::string upstream_message;
    bool control = false;  // forwarded untouched, answer untouched, not logged
    CanonicalView canonical;
    cv::Mat observation;
    std::optional<std::string> instruction;
    double prepare_ms = 0.0;  // prepare()'s own time, for the log's proxy_ms
  };

  OpenpiStep(OpenpiSettings settings, Canonicalizer& canonicalizer, const ActionMapper& mapper)
      : m_settings(std::move(settings)), m_canonicalizer(canonicalizer), m_mapper(mapper) {}

  // Throws ProtocolError (malformed or invalid).
  Prepared prepare(std::string_view message) const;
  // The message for the client; fills `entry`. Throws ProtocolError (upstream).
  std::string answer(std::string_view upstream_message, const Prepared& prepared,
                     StepEntry& entry) const;

 private:
  OpenpiSettings m_settings;
  Canonicalizer& m_canonicalizer;
  const ActionMapper& m_mapper;
};

}  // namespace eq::serve
