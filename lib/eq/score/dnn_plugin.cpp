#include "eq/score/dnn_plugin.hpp"

#include "eq/error.hpp"
#include "eq/plugin_library.hpp"

namespace eq {

DnnPlugin load_dnn_plugin(const std::vector<std::string>& folders) {
  const PluginLibrary library =
      open_plugin(kDnnPluginName, "dnn", "eq_dnn_abi_version", plugin::kDnnAbiVersion,
                  {"eq_dnn_load", "eq_dnn_forward", "eq_dnn_free"}, folders);
  DnnPlugin plugin;
  plugin.path = library.path;
  plugin.problem = library.problem;
  if (library.loaded()) {
    plugin.load = reinterpret_cast<plugin::DnnLoadFn>(library.symbol("eq_dnn_load"));
    plugin.forward = reinterpret_cast<plugin::DnnForwardFn>(library.symbol("eq_dnn_forward"));
    plugin.free = reinterpret_cast<plugin::DnnFreeFn>(library.symbol("eq_dnn_free"));
  }
  return plugin;
}

const DnnPlugin& dnn_plugin() {
  static const DnnPlugin plugin = load_dnn_plugin(plugin_search_path());
  return plugin;
}

std::int64_t Tensor::elements() const {
  std::int64_t n = 1;
  for (const auto d : shape) {
    n *= d;
  }
  return n;
}

std::string shape_text(const std::vector<std::int64_t>& shape) {
  std::string text = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    text += (i ? ", " : "") + std::to_string(shape[i]);
  }
  return text + "]";
}

Tensor to_tensor(const plugin::DnnOutput& output) {
  Tensor result;
  result.shape.assign(output.shape, output.shape + output.dims);
  result.data.assign(output.data, output.data + result.elements());
  return result;
}

DnnNetwork::DnnNetwork(const std::string& path, const DnnPlugin& plugin)
    : m_path(path), m_net(nullptr, Free{plugin.free}) {
  if (!plugin.loaded()) {
    throw Error("cannot run the ONNX model " + quote(path) + ": " + plugin.problem);
  }
  plugin::DnnMessage message;
  m_net.reset(plugin.load(path.c_str(), &message));
  if (!m_net) {
    throw Error("cannot read the ONNX model " + quote(path) + ": " + message.text);
  }
  m_forward = plugin.forward;
}

Tensor DnnNetwork::forward(const float* input, const std::vector<std::int64_t>& shape,
                           const std::string& output_name) {
  plugin::DnnOutput output;
  plugin::DnnMessage message;
  if (m_forward(m_net.get(), input, shape.data(), static_cast<int>(shape.size()),
                output_name.c_str(), &output, &message) != 0) {
    throw Error("the ONNX model " + quote(m_path) + " failed on an input of shape " +
                shape_text(shape) + ": " + message.text);
  }
  return to_tensor(output);
}

}  // namespace eq
