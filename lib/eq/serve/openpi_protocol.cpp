#include "eq/serve/openpi_protocol.hpp"

#include <chrono>

#include "eq/serve/msgpack_numpy.hpp"

namespace eq::serve {

using Kind = ProtocolError::Kind;

OpenpiStep::Prepared OpenpiStep::prepare(std::string_view message) const {
  const auto start = std::chrono::steady_clock::now();
  Prepared prepared;
  std::optional<MsgpackDocument> request;
  try {
    request.emplace(message, m_settings.max_array_bytes);
  } catch (const Error& e) {
    throw ProtocolError(Kind::malformed, std::string("the request is ") + e.what());
  }
  if (!request->is_map()) {
    throw ProtocolError(Kind::malformed, "the request is not a msgpack map");
  }
  if (request->has("__ctrl__")) {
    prepared.control = true;
    prepared.upstream_message = std::string(message);
    return prepared;
  }
  const std::string& key = m_settings.image_key;
  if (!request->has(key)) {
    throw ProtocolError(Kind::invalid, "the request has no " + quote(key) + " (the camera image)");
  }
  std::vector<std::pair<std::string, NdArray>> replaced;
  try {
    const NdArray array = request->array(key);
    prepared.observation = to_image(array, "/" + key);
    prepared.canonical = m_canonicalizer.canonicalize(prepared.observation);
    replaced.emplace_back(key, from_image(prepared.canonical.image, array.shape.size() == 3));
    for (const auto& other : m_settings.turn_keys) {
      if (!request->has(other)) {
        continue;
      }
      const NdArray o = request->array(other);
      const cv::Mat turned =
          m_canonicalizer.turn_like(to_image(o, "/" + other), prepared.canonical.record);
      replaced.emplace_back(other, from_image(turned, o.shape.size() == 3));
    }
  } catch (const ProtocolError&) {
    throw;
  } catch (const Error& e) {
    throw ProtocolError(Kind::invalid, e.what());
  }
  prepared.instruction = request->string(m_settings.instruction_key);
  prepared.upstream_message = request->pack_with(replaced);
  prepared.prepare_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return prepared;
}

std::string OpenpiStep::answer(std::string_view upstream_message, const Prepared& prepared,
                               StepEntry& entry) const {
  const auto start = std::chrono::steady_clock::now();
  try {
    const MsgpackDocument answer(upstream_message, m_settings.max_array_bytes);
    if (!answer.is_map()) {
      throw ProtocolError(Kind::upstream, "the server's answer is not a msgpack map");
    }
    action::Json canonical = answer.to_json();
    const action::Json mapped = m_mapper.to_observation(canonical, prepared.canonical.record);
    std::string sent = answer.repack(mapped);
    entry.executed_action = MsgpackDocument(sent, m_settings.max_array_bytes).to_json();
    entry.canonical_action = std::move(canonical);
    entry.observation = prepared.observation;
    entry.transform = to_json(prepared.canonical.record);
    entry.instruction = prepared.instruction;
    entry.proxy_ms =
        prepared.prepare_ms +
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return sent;
  } catch (const ProtocolError&) {
    throw;
  } catch (const Error& e) {
    throw ProtocolError(Kind::upstream, "the server's answer: " + std::string(e.what()));
  }
}

}  // namespace eq::serve
