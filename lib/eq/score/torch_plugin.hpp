#pragma once
// TorchScript models run by libtorch, reached through the TorchScript plug-in eq_torch.so
// (eq/plugin/torch_abi.hpp), which is loaded with dlopen on first use: a tool that runs no
// TorchScript model neither links nor loads libtorch (about 285 shared libraries).
//
// The plug-in is searched for like the others (eq/plugin_library.hpp) and loaded once per
// process, thread-safely. It is optional at build time (no libtorch, or the sanitizer build): a
// torchscript: scorer then fails with the loader's "was not found" message.

#include <memory>
#include <string>
#include <vector>

#include "eq/plugin/torch_abi.hpp"
#include "eq/score/dnn_plugin.hpp"

namespace eq {

constexpr const char* kTorchPluginName = "eq_torch.so";

struct TorchPlugin {
  std::string path;     // the file loaded; empty when none was
  std::string problem;  // when none was: why (see eq::PluginLibrary::problem)
  plugin::TorchLoadFn load = nullptr;
  plugin::TorchForwardFn forward = nullptr;
  plugin::TorchFreeFn free = nullptr;
  plugin::TorchSavedInTrainingFn saved_in_training = nullptr;
  plugin::TorchTrainFn train = nullptr;  // eq-fit's networks (eq/score/network_fit.hpp)
  plugin::TorchTrainedFreeFn trained_free = nullptr;

  bool loaded() const { return load != nullptr; }
};

// Looks for eq_torch.so in `folders` and loads the first that works.
TorchPlugin load_torch_plugin(const std::vector<std::string>& folders);
// The process's plug-in: load_torch_plugin(plugin_search_path()) on the first call.
const TorchPlugin& torch_plugin();

// One TorchScript module (torch.jit.script or torch.jit.trace, saved by torch.jit.save).
class TorchNetwork : public Network {
 public:
  // Reads the model at `path` onto `device` ("cpu", "cuda", "cuda:N"), to run with `threads`
  // intra-op threads. Throws eq::Error naming the file:
  //   "cannot run the TorchScript model 'm.pt': the TorchScript plug-in eq_torch.so was not
  //    found (searched: ...)"
  //   "cannot read the TorchScript model 'm.pt': <what the file is instead>" (describe_torch_file)
  //   "cannot read the TorchScript model 'm.pt': <libtorch's reason, one line>"
  // A module saved in training mode is run in eval mode; the first such model of the process
  // says so once on stderr.
  TorchNetwork(const std::string& path, const std::string& device, int threads,
               const TorchPlugin& plugin = torch_plugin());

  const std::string& path() const override { return m_path; }
  std::string format() const override { return "TorchScript"; }
  // Errors inside the module's code are given as their cause in one line (the TorchScript
  // traceback's last line) and where in the module's code it was raised.
  Tensor forward(const float* input, const std::vector<std::int64_t>& shape,
                 const std::string& output_name = "") override;
  // Whether the module was saved in training mode (it runs in eval mode all the same).
  bool saved_in_training() const { return m_saved_in_training; }

 private:
  struct Free {
    plugin::TorchFreeFn free;
    void operator()(plugin::TorchNet* net) const { free(net); }
  };

  std::string m_path;
  plugin::TorchForwardFn m_forward = nullptr;
  std::unique_ptr<plugin::TorchNet, Free> m_net;
  bool m_saved_in_training = false;
};

// What a file that libtorch cannot read as TorchScript is, from its first and last bytes, for
// the message: "no such file", "a torch.save() archive (a state_dict or a pickled module), not a
// TorchScript module: save it with torch.jit.save(torch.jit.script(model), PATH)", "an ONNX
// model, not TorchScript: use -m onnx:PATH", "not a TorchScript archive (a zip file written by
// torch.jit.save)"; empty when it looks like a TorchScript archive.
std::string describe_torch_file(const std::string& path);

}  // namespace eq
