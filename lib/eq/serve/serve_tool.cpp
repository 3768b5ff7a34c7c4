#include "eq/serve/serve_tool.hpp"

#include <memory>

#include "eq/diagnostics.hpp"
#include "eq/error.hpp"
#include "eq/serve/equivariant_step.hpp"
#include "eq/serve/http_front.hpp"
#include "eq/serve/openpi_protocol.hpp"
#include "eq/serve/openvla_protocol.hpp"
#include "eq/serve/shutdown_signals.hpp"
#include "eq/serve/step_log.hpp"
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
  const std::string scheme = websocket ? "ws://" : "http://";
  if (url.rfind(scheme, 0) != 0 || url.size() == scheme.size() ||
      url.find('/', scheme.size()) != std::string::npos) {
    throw UsageError("--upstream must be " + scheme + "HOST:PORT" +
                     (websocket ? std::string() : " (no path: the request's own is used)") +
                     " for " + (websocket ? "openpi" : "this protocol") + ", not " + quote(url));
  }
}

// openpi over websocket: the relay's hooks are OpenpiStep's.
int serve_openpi(const ServeOptions& options, const ServeProtocol& protocol,
                 Canonicalizer& canonicalizer, const ActionMapper& mapper, StepLog* log) {
  OpenpiSettings settings;
  settings.image_key = options.image_key.empty() ? protocol.image_key : options.image_key;
  settings.turn_keys = options.turn_keys;
  settings.instruction_key =
      options.instruction_key.empty() ? protocol.instruction_key : options.instruction_key;
  settings.max_array_bytes = static_cast<std::size_t>(options.max_request_bytes);
  const OpenpiStep step(settings, canonicalizer, mapper);
  RelayOptions relay_options;
  relay_options.host = options.host;
  relay_options.port = options.port < 0 ? protocol.port : options.port;
  relay_options.upstream = options.upstream;
  relay_options.timeout = options.upstream_timeout;
  relay_options.max_message_bytes = static_cast<std::size_t>(options.max_request_bytes);
  RelayHooks hooks;
  hooks.request = [&step](const std::string& message, std::shared_ptr<void>& state) {
    auto prepared = std::make_shared<OpenpiStep::Prepared>(step.prepare(message));
    std::string upstream = std::move(prepared->upstream_message);
    state = prepared;
    return upstream;
  };
  hooks.answer = [&step, log](const std::string& message, const std::shared_ptr<void>& state) {
    const auto& prepared = *static_cast<const OpenpiStep::Prepared*>(state.get());
    if (prepared.control) {
      return message;
    }
    StepEntry entry;
    std::string answer = step.answer(message, prepared, entry);
    if (log) {
      log->push(std::move(entry));
    }
    return answer;
  };
  hooks.report = [](const std::string& message) { warn(message); };
  WebsocketRelay relay(relay_options, hooks);
  int port = 0;
  try {
    port = relay.bind();
  } catch (const std::runtime_error& e) {
    throw Error(e.what());
  }
  ShutdownWaiter waiter([&relay](int) { relay.stop(); });
  warn(protocol.name + " proxy listening on ws://" + options.host + ":" + std::to_string(port) +
       " for " + options.upstream + " (" + canonicalizer.scorer_name() + ", " +
       canonicalizer.spec().group.name() +
       (log ? ", log " + quote(options.log_dir) : std::string()) + ")");
  relay.run();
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

}  // namespace

int run_serve(const ServeOptions& options) {
  const ServeProtocol& protocol = find_serve_protocol(options.protocol);
  check_upstream_url(options.upstream, protocol.websocket);
  if (options.port < -1 || options.port > 65535) {
    throw UsageError("--port must be 0 to 65535, not " + std::to_string(options.port));
  }
  if (!(options.upstream_timeout > 0) || options.upstream_timeout > 86400) {
    throw UsageError("--upstream-timeout must be more than 0 and at most 86400 seconds, not " +
                     std::to_string(options.upstream_timeout));
  }
  if (options.threads < 1 || options.threads > 256) {
    throw UsageError("--threads must be 1 to 256, not " + std::to_string(options.threads));
  }
  if (options.max_request_bytes < 1024) {
    throw UsageError("--max-request-bytes must be at least 1024, not " +
                     std::to_string(options.max_request_bytes));
  }
  const OrbitSpec spec = options.orbit.spec();
  ActionMapper mapper(action::read_schema(options.actions));
  Canonicalizer canonicalizer(spec, options.scoring.make(), options.scoring.tie_tolerance);

  std::unique_ptr<StepLog> log;
  if (!options.log_dir.empty()) {
    log = std::make_unique<StepLog>(options.log_dir, mapper.schema().to_json());
  }
  if (protocol.websocket) {
    serve_openpi(options, protocol, canonicalizer, mapper, log.get());
    return finish_serve(options, log.get());
  }
  OpenvlaSettings settings;
  settings.chunk = protocol.chunk;
  settings.image_key = options.image_key.empty() ? protocol.image_key : options.image_key;
  settings.turn_keys = options.turn_keys;
  settings.instruction_key =
      options.instruction_key.empty() ? protocol.instruction_key : options.instruction_key;
  settings.max_array_bytes = static_cast<std::size_t>(options.max_request_bytes);
  for (const auto& key : settings.turn_keys) {
    if (key == settings.image_key) {
      throw UsageError("--turn " + quote(key) + " is the camera image itself (--image)");
    }
  }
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
