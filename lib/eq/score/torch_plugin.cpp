#include "eq/score/torch_plugin.hpp"

#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>

#include "eq/diagnostics.hpp"
#include "eq/error.hpp"
#include "eq/plugin_library.hpp"

namespace eq {
namespace {

// The first `head` and last `tail` bytes of a file (all of a small one).
std::string file_ends(const std::string& path, std::size_t head, std::size_t tail) {
  std::ifstream in(path, std::ios::binary);
  std::string first(head, '\0');
  in.read(first.data(), static_cast<std::streamsize>(head));
  first.resize(static_cast<std::size_t>(in.gcount()));
  in.clear();
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::size_t>(std::max<std::streamoff>(0, in.tellg()));
  const std::size_t from = size > tail ? size - tail : 0;
  in.seekg(static_cast<std::streamoff>(from));
  std::string last(size - from, '\0');
  in.read(last.data(), static_cast<std::streamsize>(last.size()));
  last.resize(static_cast<std::size_t>(in.gcount()));
  return first + last;
}

// Says once per process and model that a model saved in training mode runs in eval mode.
void note_training_mode(const std::string& path) {
  static std::mutex mutex;
  static std::set<std::string> said;
  const std::lock_guard<std::mutex> lock(mutex);
  if (said.insert(path).second) {
    warn("the TorchScript model " + quote(path) +
         " was saved in training mode; it is run in eval mode (batch norm with its running "
         "statistics, dropout off), as torch.jit.load(...).eval() would");
  }
}

}  // namespace

std::string describe_torch_file(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::exists(path, error))
    return "no such file";
  if (std::filesystem::is_directory(path, error))
    return "a folder, not a TorchScript file";
  std::ifstream probe(path, std::ios::binary);
  if (!probe)
    return "the file cannot be opened";
  const std::string bytes = file_ends(path, 64, 1 << 16);
  if (bytes.empty())
    return "an empty file, not a TorchScript archive";
  const bool zip = bytes.compare(0, 4, "PK\x03\x04") == 0;
  const std::string save_hint =
      ", not a TorchScript module: save the model with torch.jit.save(torch.jit.script(model), "
      "PATH) (or torch.jit.trace)";
  if (zip) {
    // The central directory at the end names every entry; a TorchScript archive has code/ and
    // constants.pkl, a torch.save() archive data.pkl only.
    if (bytes.find("constants.pkl") == std::string::npos &&
        bytes.find("data.pkl") != std::string::npos) {
      return "a torch.save() archive (a state_dict or a pickled module)" + save_hint;
    }
    return "";
  }
  if (static_cast<unsigned char>(bytes[0]) == 0x80)
    return "a torch.save() file of the legacy format (a pickle)" + save_hint;
  // ONNX: a protobuf ModelProto, field 1 (ir_version, a varint: tag 0x08) first, and an opset
  // import naming the domain "" or "ai.onnx"; "onnx" or "pytorch" appears as producer_name.
  if (bytes[0] == 0x08 &&
      (bytes.find("pytorch") != std::string::npos || bytes.find("onnx") != std::string::npos ||
       bytes.find("ONNX") != std::string::npos)) {
    return "an ONNX model, not TorchScript: use -m onnx:" + path;
  }
  return "not a TorchScript archive (a zip file written by torch.jit.save)";
}

TorchPlugin load_torch_plugin(const std::vector<std::string>& folders) {
  const PluginLibrary library =
      open_plugin(kTorchPluginName, "TorchScript", "eq_torch_abi_version", plugin::kTorchAbiVersion,
                  {"eq_torch_load", "eq_torch_forward", "eq_torch_free",
                   "eq_torch_saved_in_training_mode", "eq_torch_train", "eq_torch_trained_free"},
                  folders);
  TorchPlugin plugin;
  plugin.path = library.path;
  plugin.problem = library.problem;
  if (library.loaded()) {
    plugin.load = reinterpret_cast<plugin::TorchLoadFn>(library.symbol("eq_torch_load"));
    plugin.forward = reinterpret_cast<plugin::TorchForwardFn>(library.symbol("eq_torch_forward"));
    plugin.free = reinterpret_cast<plugin::TorchFreeFn>(library.symbol("eq_torch_free"));
    plugin.saved_in_training = reinterpret_cast<plugin::TorchSavedInTrainingFn>(
        library.symbol("eq_torch_saved_in_training_mode"));
    plugin.train = reinterpret_cast<plugin::TorchTrainFn>(library.symbol("eq_torch_train"));
    plugin.trained_free =
        reinterpret_cast<plugin::TorchTrainedFreeFn>(library.symbol("eq_torch_trained_free"));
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
  const std::string what = describe_torch_file(path);
  if (!what.empty()) {
    throw Error("cannot read the TorchScript model " + quote(path) + ": " + what);
  }
  plugin::DnnMessage message;
  m_net.reset(plugin.load(path.c_str(), device.c_str(), threads, &message));
  if (!m_net) {
    throw Error("cannot read the TorchScript model " + quote(path) + ": " + message.text);
  }
  m_forward = plugin.forward;
  m_saved_in_training = plugin.saved_in_training(m_net.get()) != 0;
  if (m_saved_in_training) {
    note_training_mode(path);
  }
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
