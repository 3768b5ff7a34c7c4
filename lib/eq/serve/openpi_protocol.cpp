#include "eq/serve/openpi_protocol.hpp"

#include <chrono>

#include "eq/serve/msgpack_numpy.hpp"

namespace eq::serve {
namespace {

using Kind = ProtocolError::Kind;
using Clock = std::chrono::steady_clock;

double openpi_ms(Clock::duration d) {
  return std::chrono::duration<double, std::milli>(d).count();
}

// The image at `path`, read in its layout; throws ProtocolError (invalid).
ImageArray openpi_image(const MsgpackDocument& request, const MemberPath& path, ImageLayout layout,
                        NdArray& array) {
  try {
    array = request.array(path);
    return to_image(array, layout, path.display());
  } catch (const Error& e) {
    throw ProtocolError(Kind::invalid, e.what());
  }
}

NdArray openpi_encode(const cv::Mat& image, const ImageArray& read, const std::string& dtype) {
  NdArray out = from_image(image, read.layout, read.channel_axis);
  out.dtype = dtype;
  return out;
}

}  // namespace

OpenpiStep::Prepared OpenpiStep::prepare(std::string_view message) const {
  const auto start = Clock::now();
  Prepared prepared;
  std::optional<MsgpackDocument> request;
  try {
    request.emplace(message, m_settings.max_array_bytes);
  } catch (const Error&) {
    request.reset();
  }
  if (!request || !request->is_map() || request->is_array() ||
      (!request->has(m_settings.image) && request->image_pointers().empty())) {
    // Not an observation the proxy can canonicalize, and no image anywhere: the server's to
    // answer (openpi's traceback for bytes that are not msgpack, vLLM-Omni's reset status).
    prepared.passthrough = true;
    prepared.upstream_message = std::string(message);
    return prepared;
  }
  const MemberPath& key = m_settings.image;
  if (!request->has(key)) {
    std::string images;
    for (const auto& p : request->image_pointers()) {
      images += (images.empty() ? "" : ", ") + MemberPath::parse(p).display();
    }
    throw ProtocolError(Kind::invalid, "the request has no " + quote(key.display()) +
                                           " (the camera image, --image); its images are " +
                                           images);
  }
  std::vector<std::pair<MemberPath, NdArray>> replaced;
  NdArray array;
  const ImageArray read = openpi_image(*request, key, m_settings.layout, array);
  m_notes.note(key.display(), array.shape, read.layout, m_settings.layout);
  prepared.observation = read.image;
  prepared.layout = read.layout;
  try {
    prepared.canonical = m_canonicalizer.canonicalize(prepared.observation);
  } catch (const Error& e) {
    throw ProtocolError(Kind::invalid, key.display() + ": " + e.what());
  }
  replaced.emplace_back(key, openpi_encode(prepared.canonical.image, read, array.dtype));
  for (const auto& other : m_settings.turn) {
    if (!request->has(other)) {
      continue;
    }
    NdArray other_array;
    const ImageArray other_read = openpi_image(*request, other, m_settings.layout, other_array);
    m_notes.note(other.display(), other_array.shape, other_read.layout, m_settings.layout);
    cv::Mat turned;
    try {
      turned = m_canonicalizer.turn_like(other_read.image, prepared.canonical.record);
    } catch (const Error& e) {
      throw ProtocolError(Kind::invalid, other.display() + ": " + e.what());
    }
    replaced.emplace_back(other, openpi_encode(turned, other_read, other_array.dtype));
  }
  prepared.instruction = request->string(m_settings.instruction);
  prepared.upstream_message = request->pack_with(replaced);
  prepared.prepare_ms = openpi_ms(Clock::now() - start);
  return prepared;
}

std::string OpenpiStep::answer(std::string_view upstream_message, const Prepared& prepared,
                               StepEntry& entry) const {
  const auto start = Clock::now();
  std::optional<MsgpackDocument> answer;
  try {
    answer.emplace(upstream_message, m_settings.max_array_bytes);
  } catch (const Error& e) {
    throw ProtocolError(Kind::upstream, std::string("the server's answer is ") + e.what());
  }
  const MemberPath type = MemberPath::parse("type");
  if (answer->is_map() && !answer->is_array() && answer->string(type) == "error") {
    const auto message = answer->string(MemberPath::parse("message"));
    throw ProtocolError(Kind::relayed,
                        "the server answered an error: " + message.value_or("(no message)"));
  }
  if (!answer->is_map()) {
    throw ProtocolError(Kind::upstream, "the server's answer is not a msgpack map or array");
  }
  try {
    // A bare chunk (vLLM-Omni) is seen as {"actions": chunk}.
    const bool bare = answer->is_array();
    action::Json canonical =
        bare ? action::Json{{"actions", answer->to_json()}} : answer->to_json();
    const action::Json mapped = m_mapper.to_observation(canonical, prepared.canonical.record);
    std::string sent = answer->repack(bare ? mapped.at("actions") : mapped);
    const MsgpackDocument sent_document(sent, m_settings.max_array_bytes);
    const action::Json executed = sent_document.to_json();
    entry.executed_action = bare ? action::Json{{"actions", executed}} : executed;
    for (const auto& pointer : sent_document.float32_pointers())
      entry.executed_float32.push_back(bare ? "/actions" + pointer : pointer);
    entry.canonical_action = std::move(canonical);
    entry.observation = prepared.observation;
    entry.transform = to_json(prepared.canonical.record);
    entry.instruction = prepared.instruction;
    entry.image = m_settings.image.display();
    entry.layout = layout_name(prepared.layout);
    entry.approximate = m_mapper.approximate();
    entry.proxy_ms = prepared.prepare_ms + openpi_ms(Clock::now() - start);
    return sent;
  } catch (const ProtocolError&) {
    throw;
  } catch (const Error& e) {
    throw ProtocolError(Kind::upstream, "the server's answer: " + std::string(e.what()));
  }
}

}  // namespace eq::serve
