#include "eq/serve/serve_tool.hpp"

#include <memory>
#include <sstream>
#include <stdexcept>

#include "eq/diagnostics.hpp"
#include "eq/error.hpp"
#include "eq/serve/equivariant_step.hpp"
#include "eq/serve/http_front.hpp"
#include "eq/serve/member_path.hpp"
#include "eq/serve/openpi_protocol.hpp"
#include "eq/serve/openvla_protocol.hpp"
#include "eq/serve/shutdown_signals.hpp"
#include "eq/serve/step_log.hpp"
#include "eq/serve/websocket_client.hpp"
#include "eq/serve/websocket_relay.hpp"

namespace eq::serve {
namespace {

struct ServeProtocol {
  std::string name;
  int port;
  std::string image_key;
  std::string instruction_key;
  bool chunk;
  bool websocket;
};

const std::vector<ServeProtocol>& serve_protocols() {
  static const std::vector<ServeProtocol> table = {
      {"openvla", 8000, "image", "instruction", false, false},
      {"openvla-oft", 8777, "full_image", "instruction", true, false},
      {"openpi", 8000, "observation/image", "prompt", true, true},
  };
  return table;
}

const ServeProtocol& find_serve_protocol(const std::string& name) {
  std::vector<std::string> names;
  for (const auto& p : serve_protocols()) {
    if (p.name == name) {
      return p;
    }
    names.push_back(p.name);
  }
  throw UsageError("unknown protocol " + quote(name) + did_you_mean(name, names));
}

void check_upstream_url(const std::string& url, bool websocket) {
  if (websocket) {
    try {
      (void)UpstreamUrl::parse(url);
    } catch (const std::invalid_argument& e) {
      throw UsageError(
          "--upstream must be ws://HOST:PORT[/PATH] or wss://HOST:PORT[/PATH] for "
          "openpi, not " +
          quote(url) + " (" + e.what() + ")");
    }
    return;
  }
  const std::string scheme = url.rfind("https://", 0) == 0 ? "https://" : "http://";
  if (url.rfind(scheme, 0) != 0 || url.size() == scheme.size() ||
      url.find('/', scheme.size()) != std::string::npos) {
    throw UsageError(
        "--upstream must be http://HOST:PORT or https://HOST:PORT (no path: the "
        "request's own is used) for this protocol, not " +
        quote(url));
  }
}

ImageLayout parse_layout(const std::string& text) {
  if (text == "auto") {
    return ImageLayout::detect;
  }
  if (text == "hwc") {
    return ImageLayout::hwc;
  }
  if (text == "chw") {
    return ImageLayout::chw;
  }
  throw UsageError("--layout must be auto, hwc or chw, not " + quote(text));
}

// The image members: --image (or the protocol's), then --turn, none twice.
struct ImageMembers {
  MemberPath image;
  std::vector<MemberPath> turn;
  MemberPath instruction;
};

ImageMembers image_members(const ServeOptions& options, const ServeProtocol& protocol) {
  ImageMembers out{
      MemberPath::parse(options.image_key.empty() ? protocol.image_key : options.image_key),
      {},
      MemberPath::parse(options.instruction_key.empty() ? protocol.instruction_key
                                                        : options.instruction_key)};
  for (const auto& key : options.turn_keys) {
    MemberPath path = MemberPath::parse(key);
    if (path == out.image) {
      throw UsageError("--turn " + quote(key) + " is the camera image itself (--image)");
    }
    for (const auto& other : out.turn) {
      if (other == path) {
        throw UsageError("--turn " + quote(key) + " is given twice");
      }
    }
    out.turn.push_back(std::move(path));
  }
  return out;
}

// What eq-serve says at start about the schema: an approximate world map (every logged step is
// marked), and a normalisation, which the servers' answers never need.
void warn_about_schema(const ActionMapper& mapper) {
  if (mapper.approximate()) {
    warn("the world map is an approximation: " + mapper.approximation() +
         " (every logged step is marked \"eq_approximate\": true)");
  }
  if (mapper.schema().normalizes()) {
    warn(
        "the schema un-normalises the actions before turning them and normalises them again, "
        "but the OpenVLA, OpenVLA-OFT and openpi servers answer actions already un-normalised "
        "(in the environment's units): for LIBERO give --preset libero, not openvla-libero "
        "(eq-serve(1), Actions)");
  }
}

// openpi over websocket: the relay's hooks are OpenpiStep's.
int serve_openpi(const ServeOptions& options, const ServeProtocol& protocol,
                 const ImageMembers& members, Canonicalizer& canonicalizer,
                 const ActionMapper& mapper, StepLog* log) {
  OpenpiSettings settings;
  settings.image = members.image;
  settings.turn = members.turn;
  settings.instruction = members.instruction;
  settings.layout = parse_layout(options.layout);
  settings.max_array_bytes = static_cast<std::size_t>(options.max_request_bytes);
  const OpenpiStep step(settings, canonicalizer, mapper);
  RelayOptions relay_options;
  relay_options.host = options.host;
  relay_options.port = options.port < 0 ? protocol.port : options.port;
  relay_options.upstream = options.upstream;
  relay_options.timeout = options.upstream_timeout;
  relay_options.wait = options.upstream_wait;
  relay_options.max_message_bytes = static_cast<std::size_t>(options.max_request_bytes);
  RelayHooks hooks;
  hooks.request = [&step](const std::string& message, std::shared_ptr<void>& state,
                          bool& passthrough) {
    auto prepared = std::make_shared<OpenpiStep::Prepared>(step.prepare(message));
    passthrough = prepared->passthrough;
    std::string upstream = std::move(prepared->upstream_message);
    state = prepared;
    return upstream;
  };
  hooks.answer = [&step, log](const std::string& message, const std::shared_ptr<void>& state) {
    const auto& prepared = *static_cast<const OpenpiStep::Prepared*>(state.get());
    StepEntry entry;
    std::string answer;
    try {
      answer = step.answer(message, prepared, entry);
    } catch (const ProtocolError& e) {
      if (e.kind() != ProtocolError::Kind::relayed) {
        throw;
      }
      warn(e.what());
      return message;  // the server's own error, as it sent it
    }
    if (log) {
      log->push(std::move(entry));
    }
    return answer;
  };
  hooks.report = [](const std::string& message) { warn(message); };
  std::unique_ptr<WebsocketRelay> relay;
  int port = 0;
  try {
    relay = std::make_unique<WebsocketRelay>(relay_options, hooks);
    port = relay->bind();
  } catch (const std::exception& e) {
    throw Error(e.what());
  }
  ShutdownWaiter waiter([&relay](int) { relay->stop(); });
  warn(protocol.name + " proxy listening on ws://" + options.host + ":" + std::to_string(port) +
       " for " + options.upstream + " (" + canonicalizer.scorer_name() + ", " +
       canonicalizer.spec().group.name() +
       (log ? ", log " + quote(options.log_dir) : std::string()) + ")");
  relay->run();
  waiter.stop();
  return 0;
}

// Closes the log after the front stopped: every step answered is written.
int finish_serve(const ServeOptions& options, StepLog* log) {
  if (log) {
    log->close();
    warn("stopped; " + std::to_string(log->written()) + " steps logged in " +
         quote(options.log_dir));
    return log->failed() ? 2 : 0;
  }
  warn("stopped");
  return 0;
}

std::string seconds_text(double seconds) {
  std::ostringstream text;
  text << seconds;
  return text.str();
}

}  // namespace

int run_serve(const ServeOptions& options) {
  const ServeProtocol& protocol = find_serve_protocol(options.protocol);
  check_upstream_url(options.upstream, protocol.websocket);
  if (options.port < -1 || options.port > 65535) {
    throw UsageError("--port must be 0 to 65535, not " + std::to_string(options.port));
  }
  if (!(options.upstream_timeout > 0) || options.upstream_timeout > 86400) {
    throw UsageError("--upstream-timeout must be more than 0 and at most 86400 seconds, not " +
                     seconds_text(options.upstream_timeout));
  }
  if (!(options.upstream_wait >= 0) || options.upstream_wait > 86400) {
    throw UsageError("--upstream-wait must be 0 to 86400 seconds, not " +
                     seconds_text(options.upstream_wait));
  }
  if (options.threads < 1 || options.threads > 256) {
    throw UsageError("--threads must be 1 to 256, not " + std::to_string(options.threads));
  }
  if (options.max_request_bytes < 1024) {
    throw UsageError("--max-request-bytes must be at least 1024, not " +
                     std::to_string(options.max_request_bytes));
  }
  const ImageMembers members = image_members(options, protocol);
  const ImageLayout layout = parse_layout(options.layout);
  const OrbitSpec spec = options.orbit.spec();
  ActionMapper mapper(action::read_schema(options.actions));
  Canonicalizer canonicalizer(spec, options.scoring.make(), options.scoring.tie_tolerance);
  warn_about_schema(mapper);

  std::unique_ptr<StepLog> log;
  if (!options.log_dir.empty()) {
    log = std::make_unique<StepLog>(options.log_dir, mapper.schema().to_json());
  }
  if (protocol.websocket) {
    serve_openpi(options, protocol, members, canonicalizer, mapper, log.get());
    return finish_serve(options, log.get());
  }
  OpenvlaSettings settings;
  settings.chunk = protocol.chunk;
  settings.image = members.image;
  settings.turn = members.turn;
  settings.instruction = members.instruction;
  settings.layout = layout;
  settings.max_array_bytes = static_cast<std::size_t>(options.max_request_bytes);
  OpenvlaStep step(settings, canonicalizer, mapper);
  HttpFrontOptions front_options;
  front_options.host = options.host;
  front_options.port = options.port < 0 ? protocol.port : options.port;
  front_options.upstream = options.upstream;
  front_options.upstream_timeout = options.upstream_timeout;
  front_options.threads = options.threads;
  front_options.max_request_bytes = static_cast<std::size_t>(options.max_request_bytes);
  HttpFront front(front_options, step, log.get());
  const int port = front.bind();
  ShutdownWaiter waiter([&front](int) { front.stop(); });
  warn(protocol.name + " proxy listening on http://" + options.host + ":" + std::to_string(port) +
       " for " + options.upstream + " (" + canonicalizer.scorer_name() + ", " + spec.group.name() +
       (log ? ", log " + quote(options.log_dir) : std::string()) + ")");
  front.run();
  waiter.stop();
  return finish_serve(options, log.get());
}

}  // namespace eq::serve
