#pragma once
// How a network scorer (onnx:, torchscript:; eq/score/onnx.hpp) runs: the options --device,
// --intra-threads and --no-probe of the tools that score (eq/tool_options.hpp).

#include <string>

namespace eq {

struct NetworkSettings {
  std::string device = "cpu";  // TorchScript: "cpu", "cuda", "cuda:N"; ONNX: "cpu" only
  // Intra-op threads of one forward pass (TorchScript). Each -j worker has its own scorer, so
  // the default 1 makes -j N use N cores, not N times libtorch's default of one per core.
  int threads = 1;
  bool probe = true;  // check the network before its scores are used (eq/score/onnx.hpp)
};

}  // namespace eq
