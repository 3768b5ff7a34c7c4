#include "eq/serve/openvla_protocol.hpp"

#include "eq/serve/json_blobs.hpp"
#include "eq/serve/json_numpy.hpp"

namespace eq::serve {
namespace {

using OJson = nlohmann::ordered_json;
using Kind = ProtocolError::Kind;

OJson openvla_parse(const std::string& text, Kind kind, const std::string& what) {
  OJson value = parse_json_blobs(text);
  if (value.is_discarded()) {
    throw ProtocolError(kind, what + " is not valid JSON");
  }
  return value;
}

// The image at `key` of the request, decoded; throws `invalid` naming the key.
cv::Mat openvla_image(const OJson& request, const std::string& key, std::size_t limit,
                      bool& channel_axis) {
  const auto it = request.find(key);
  if (it == request.end()) {
    throw ProtocolError(Kind::invalid, "the request has no " + quote(key) + " (the camera image)");
  }
  if (!is_numpy_object(*it)) {
    throw ProtocolError(Kind::invalid,
                        "the request's " + quote(key) +
                            " is not a json-numpy array (an object with \"__numpy__\")");
  }
  try {
    const NdArray array = decode_numpy_object(*it, limit, "/" + key);
    channel_axis = array.shape.size() == 3;
    return to_image(array, "/" + key);
  } catch (const ProtocolError&) {
    throw;
  } catch (const Error& e) {
    throw ProtocolError(Kind::invalid, e.what());
  }
}

}  // namespace

OpenvlaStep::Prepared OpenvlaStep::prepare(const std::string& body) const {
  Prepared prepared;
  OJson request = openvla_parse(body, Kind::malformed, "the request body");
  if (!request.is_object()) {
    throw ProtocolError(Kind::malformed, "the request body must be a JSON object, not " +
                                             std::string(request.type_name()));
  }
  if (request.contains("encoded")) {
    if (request.size() != 1 || !request["encoded"].is_string()) {
      throw ProtocolError(Kind::invalid,
                          "a double-encoded request must be {\"encoded\": \"<JSON text>\"} alone");
    }
    prepared.double_encoded = true;
    request = openvla_parse(request["encoded"].get<std::string>(), Kind::invalid,
                            "the \"encoded\" request");
    if (!request.is_object()) {
      throw ProtocolError(Kind::invalid, "the \"encoded\" request must be a JSON object");
    }
  }
  const std::size_t limit = m_settings.max_array_bytes;
  bool channel_axis = true;
  prepared.observation = openvla_image(request, m_settings.image_key, limit, channel_axis);
  try {
    prepared.canonical = m_canonicalizer.canonicalize(prepared.observation);
  } catch (const Error& e) {
    throw ProtocolError(Kind::invalid, "/" + m_settings.image_key + ": " + e.what());
  }
  request[m_settings.image_key] =
      encode_numpy_object(from_image(prepared.canonical.image, channel_axis));
  for (const auto& key : m_settings.turn_keys) {
    if (!request.contains(key)) {
      continue;
    }
    bool axis = true;
    const cv::Mat other = openvla_image(request, key, limit, axis);
    cv::Mat turned;
    try {
      turned = m_canonicalizer.turn_like(other, prepared.canonical.record);
    } catch (const Error& e) {
      throw ProtocolError(Kind::invalid, "/" + key + ": " + e.what());
    }
    request[key] = encode_numpy_object(from_image(turned, axis));
  }
  const auto instruction = request.find(m_settings.instruction_key);
  if (instruction != request.end() && instruction->is_string()) {
    prepared.instruction = instruction->get<std::string>();
  }
  prepared.upstream_body = dump_json_blobs(request);
  if (prepared.double_encoded) {
    prepared.upstream_body = OJson{{"encoded", prepared.upstream_body}}.dump();
  }
  return prepared;
}

std::string OpenvlaStep::answer(const std::string& upstream_body, const Prepared& prepared,
                                StepEntry& entry) const {
  OJson answer = openvla_parse(upstream_body, Kind::upstream, "the server's answer");
  if (answer.is_string() && answer.get<std::string>() == "error") {
    throw ProtocolError(Kind::upstream, "the server answered \"error\" (its handler failed)");
  }
  if (prepared.double_encoded) {
    if (!answer.is_string()) {
      throw ProtocolError(Kind::upstream,
                          "the server's answer to a double-encoded request is not a JSON string");
    }
    answer =
        openvla_parse(answer.get<std::string>(), Kind::upstream, "the server's encoded answer");
  }
  const std::string key = m_settings.chunk ? "actions" : "action";
  try {
    std::vector<NumpySlot> slots = unpack_numpy(answer, m_settings.max_array_bytes);
    action::Json canonical = action::Json::object();
    canonical[key] = answer;
    action::Json mapped = m_mapper.to_observation(canonical, prepared.canonical.record);
    OJson sent = mapped[key];
    pack_numpy(sent, slots);
    // What the client decodes: the values rounded to the answer's dtypes.
    OJson decoded = sent;
    unpack_numpy(decoded, m_settings.max_array_bytes);
    entry.executed_action = action::Json::object();
    entry.executed_action[key] = decoded;
    entry.canonical_action = std::move(canonical);
    entry.observation = prepared.observation;
    entry.transform = to_json(prepared.canonical.record);
    entry.instruction = prepared.instruction;
    const std::string text = sent.dump();
    return prepared.double_encoded ? OJson(text).dump() : text;
  } catch (const ProtocolError&) {
    throw;
  } catch (const Error& e) {
    throw ProtocolError(Kind::upstream, "the server's answer: " + std::string(e.what()));
  }
}

}  // namespace eq::serve
