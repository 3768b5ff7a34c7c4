#include "eq/score/torch_plugin.hpp"

#include "eq/error.hpp"
#include "eq/plugin_library.hpp"

namespace eq {

TorchPlugin load_torch_plugin(const std::vector<std::string>& folders) {
  const PluginLibrary library =
      open_plugin(kTorchPluginName, "TorchScript", "eq_torch_abi_version", plugin::kTorchAbiVersion,
                  {"eq_torch_load", "eq_torch_forward", "eq_torch_free"}, folders);
  TorchPlugin plugin;
  plugin.path = library.path;
  plugin.problem = library.problem;
  if (library.loaded()) {
    plugin.load = reinterpret_cast<plugin::TorchLoadFn>(library.symbol("eq_torch_load"));
    plugin.forward = reinterpret_cast<plugin::TorchForwardFn>(library.symbol("eq_torch_forward"));
    plugin.free = reinterpret_cast<plugin::TorchFreeFn>(library.symbol("eq_torch_free"));
  }
  return plugin;
}

const TorchPlugin& torch_plugin() {
  static const TorchPlugin plugin = load_torch_plugin(plugin_search_path());
  return plugin;
}

TorchNetwork::TorchNetwork(const std::string& path, const std::string& device, int threads,
                           const TorchPlugin& plugin)
    : m_path(path), m_net(nullptr, Free{plugin.free}) {
  if (!plugin.loaded()) {
    throw Error("cannot run the TorchScript model " + quote(path) + ": " + plugin.problem);
  }
  plugin::DnnMessage message;
  m_net.reset(plugin.load(path.c_str(), device.c_str(), threads, &message));
  if (!m_net) {
    throw Error("cannot read the TorchScript model " + quote(path) + ": " + message.text);
  }
  m_forward = plugin.forward;
}

Tensor TorchNetwork::forward(const float* input, const std::vector<std::int64_t>& shape,
                             const std::string& output_name) {
  plugin::DnnOutput output;
  plugin::DnnMessage message;
  if (m_forward(m_net.get(), input, shape.data(), static_cast<int>(shape.size()),
                output_name.c_str(), &output, &message) != 0) {
    throw Error("the TorchScript model " + quote(m_path) + " failed on an input of shape " +
                shape_text(shape) + ": " + message.text);
  }
  return to_tensor(output);
}

}  // namespace eq
