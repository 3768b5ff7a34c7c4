#include "eq/serve/openvla_protocol.hpp"

#include "eq/serve/json_blobs.hpp"
#include "eq/serve/json_numpy.hpp"

namespace eq::serve {
namespace {

using OJson = nlohmann::ordered_json;
using Kind = ProtocolError::Kind;

// FastAPI's 422 answers (fastapi/routing.py, request body parsing, with pydantic 2's error
// form): one entry of the detail list.
std::string openvla_unprocessable(const std::string& type, OJson loc, const std::string& msg,
                                  OJson input, const OJson* ctx = nullptr) {
  OJson entry = {
      {"type", type}, {"loc", std::move(loc)}, {"msg", msg}, {"input", std::move(input)}};
  if (ctx) {
    entry["ctx"] = *ctx;
  }
  return OJson{{"detail", OJson::array({entry})}}.dump();
}

// The input FastAPI echoes in a 422, "..." when it is long.
OJson openvla_echo(const OJson& value) {
  return value.dump().size() <= 1000 ? value : OJson("...");
}

// Why a text is not JSON, and where (as Python's json counts: the 0-based position).
ProtocolError openvla_not_json(const std::string& text) {
  std::string reason = "not valid JSON";
  std::size_t position = 0;
  try {
    const OJson parsed = OJson::parse(text);
    reason = "not valid JSON (" + std::string(parsed.type_name()) + ")";
  } catch (const OJson::parse_error& e) {
    reason = e.what();
    const std::size_t cut = reason.find("] ");
    if (cut != std::string::npos) {
      reason = reason.substr(cut + 2);
    }
    position = e.byte > 0 ? e.byte - 1 : 0;
  }
  const OJson ctx = {{"error", reason}};
  return ProtocolError(Kind::malformed, "the request body is not valid JSON (" + reason + ")",
                       openvla_unprocessable("json_invalid", OJson::array({"body", position}),
                                             "JSON decode error", OJson::object(), &ctx));
}

// FastAPI parses the body as JSON only when there is no Content-Type or it is application/json
// or application/...+json; any other body is bytes, which are not a dictionary.
bool openvla_json_media(const std::string& content_type) {
  if (content_type.empty()) {
    return true;
  }
  std::string type = content_type.substr(0, content_type.find(';'));
  while (!type.empty() && (type.back() == ' ' || type.back() == '\t')) {
    type.pop_back();
  }
  for (char& c : type) {
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  if (type.rfind("application/", 0) != 0) {
    return false;
  }
  const std::string subtype = type.substr(12);
  return subtype == "json" ||
         (subtype.size() > 5 && subtype.compare(subtype.size() - 5, 5, "+json") == 0);
}

OJson* openvla_member(OJson& request, const MemberPath& path) {
  OJson* at = &request;
  for (const auto& key : path.keys) {
    if (!at->is_object() || is_numpy_object(*at)) {
      return nullptr;
    }
    const auto it = at->find(key);
    if (it == at->end()) {
      return nullptr;
    }
    at = &*it;
  }
  return at;
}

// The image at `path`, decoded as json-numpy and read in its layout; throws ProtocolError:
// undecodable when json-numpy could not decode it (`double_encoded`: invalid, the handler's own
// json.loads fails), invalid when it is not an image.
ImageArray openvla_image(const OJson& value, const MemberPath& path, ImageLayout layout,
                         std::size_t limit, bool double_encoded, NdArray& array) {
  const std::string where = path.display();
  if (!is_numpy_object(value)) {
    throw ProtocolError(Kind::invalid, "the request's " + where +
                                           " is not a json-numpy array (an object with "
                                           "\"__numpy__\")");
  }
  try {
    array = decode_numpy_object(value, limit, where);
  } catch (const NumpyDecodeError& e) {
    throw ProtocolError(double_encoded ? Kind::invalid : Kind::undecodable, e.what());
  } catch (const Error& e) {
    throw ProtocolError(Kind::invalid, e.what());
  }
  try {
    return to_image(array, layout, where);
  } catch (const Error& e) {
    throw ProtocolError(Kind::invalid, e.what());
  }
}

OJson openvla_encode(const cv::Mat& image, const ImageArray& read, const std::string& dtype) {
  NdArray out = from_image(image, read.layout, read.channel_axis);
  out.dtype = dtype;  // the client's spelling of uint8
  return encode_numpy_object(out);
}

}  // namespace

OpenvlaStep::Prepared OpenvlaStep::prepare(const std::string& body,
                                           const std::string& content_type) const {
  Prepared prepared;
  if (body.empty()) {
    throw ProtocolError(
        Kind::malformed, "the request has no body",
        openvla_unprocessable("missing", OJson::array({"body"}), "Field required", nullptr));
  }
  if (!openvla_json_media(content_type)) {
    throw ProtocolError(
        Kind::malformed,
        "the request's Content-Type " + quote(content_type) +
            " is not JSON (FastAPI reads such a body as bytes, not a dictionary)",
        openvla_unprocessable("dict_type", OJson::array({"body"}),
                              "Input should be a valid dictionary", openvla_echo(OJson(body))));
  }
  OJson request = parse_json_blobs(body);
  if (request.is_discarded()) {
    throw openvla_not_json(body);
  }
  if (!request.is_object()) {
    throw ProtocolError(
        Kind::malformed,
        "the request body must be a JSON object, not " + std::string(request.type_name()),
        openvla_unprocessable("dict_type", OJson::array({"body"}),
                              "Input should be a valid dictionary", openvla_echo(request)));
  }
  if (request.contains("encoded")) {
    // The handler's own assertion and json.loads: failures there are its "error".
    if (request.size() != 1 || !request["encoded"].is_string()) {
      throw ProtocolError(Kind::invalid,
                          "a double-encoded request must be {\"encoded\": \"<JSON text>\"} alone");
    }
    prepared.double_encoded = true;
    request = parse_json_blobs(request["encoded"].get_ref<const std::string&>());
    if (request.is_discarded() || !request.is_object()) {
      throw ProtocolError(Kind::invalid, "the \"encoded\" request is not a JSON object");
    }
  }
  const std::size_t limit = m_settings.max_array_bytes;
  OJson* image = openvla_member(request, m_settings.image);
  if (!image) {
    throw ProtocolError(Kind::invalid, "the request has no " + quote(m_settings.image.display()) +
                                           " (the camera image, --image)");
  }
  NdArray array;
  const ImageArray read = openvla_image(*image, m_settings.image, m_settings.layout, limit,
                                        prepared.double_encoded, array);
  m_notes.note(m_settings.image.display(), array.shape, read.layout, m_settings.layout);
  prepared.observation = read.image;
  prepared.layout = read.layout;
  try {
    prepared.canonical = m_canonicalizer.canonicalize(prepared.observation);
  } catch (const Error& e) {
    throw ProtocolError(Kind::invalid, m_settings.image.display() + ": " + e.what());
  }
  *image = openvla_encode(prepared.canonical.image, read, array.dtype);
  for (const auto& path : m_settings.turn) {
    OJson* other = openvla_member(request, path);
    if (!other) {
      continue;
    }
    NdArray other_array;
    const ImageArray other_read =
        openvla_image(*other, path, m_settings.layout, limit, prepared.double_encoded, other_array);
    m_notes.note(path.display(), other_array.shape, other_read.layout, m_settings.layout);
    cv::Mat turned;
    try {
      turned = m_canonicalizer.turn_like(other_read.image, prepared.canonical.record);
    } catch (const Error& e) {
      throw ProtocolError(Kind::invalid, path.display() + ": " + e.what());
    }
    *other = openvla_encode(turned, other_read, other_array.dtype);
  }
  const OJson* instruction = openvla_member(request, m_settings.instruction);
  if (instruction && instruction->is_string()) {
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
  OJson answer = parse_json_blobs(upstream_body);
  if (answer.is_discarded()) {
    throw ProtocolError(Kind::upstream, "the server's answer is not valid JSON");
  }
  if (answer.is_string() && answer.get<std::string>() == "error") {
    throw ProtocolError(Kind::relayed, "the server answered \"error\" (its handler failed)");
  }
  if (prepared.double_encoded) {
    if (!answer.is_string()) {
      throw ProtocolError(Kind::upstream,
                          "the server's answer to a double-encoded request is not a JSON string");
    }
    answer = parse_json_blobs(answer.get_ref<const std::string&>());
    if (answer.is_discarded()) {
      throw ProtocolError(Kind::upstream, "the server's encoded answer is not valid JSON");
    }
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
    for (const auto& slot : slots) {
      if (is_float32_dtype(slot.dtype))
        entry.executed_float32.push_back("/" + key + slot.pointer.to_string());
    }
    entry.canonical_action = std::move(canonical);
    entry.observation = prepared.observation;
    entry.transform = to_json(prepared.canonical.record);
    entry.instruction = prepared.instruction;
    entry.image = m_settings.image.display();
    entry.layout = layout_name(prepared.layout);
    entry.approximate = m_mapper.approximate();
    const std::string text = dump_json_blobs(sent);
    return prepared.double_encoded ? OJson(text).dump() : text;
  } catch (const ProtocolError&) {
    throw;
  } catch (const Error& e) {
    throw ProtocolError(Kind::upstream, "the server's answer: " + std::string(e.what()));
  }
}

}  // namespace eq::serve
