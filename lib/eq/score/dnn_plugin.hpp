#pragma once
// ONNX networks run by OpenCV's dnn module, reached through the dnn plug-in eq_dnn.so
// (eq/plugin/dnn_abi.hpp), which is loaded with dlopen on first use: a tool that runs no network
// neither links nor loads opencv_dnn.
//
// The plug-in is searched for like the imgcodecs plug-in (eq/plugin_library.hpp) and loaded
// once per process, thread-safely.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "eq/plugin/dnn_abi.hpp"

namespace eq {

constexpr const char* kDnnPluginName = "eq_dnn.so";

struct DnnPlugin {
  std::string path;     // the file loaded; empty when none was
  std::string problem;  // when none was: why (see eq::PluginLibrary::problem)
  plugin::DnnLoadFn load = nullptr;
  plugin::DnnForwardFn forward = nullptr;
  plugin::DnnFreeFn free = nullptr;

  bool loaded() const { return load != nullptr; }
};

// Looks for eq_dnn.so in `folders` and loads the first that works.
DnnPlugin load_dnn_plugin(const std::vector<std::string>& folders);
// The process's plug-in: load_dnn_plugin(plugin_search_path()) on the first call.
const DnnPlugin& dnn_plugin();

// A float tensor, row-major, batch first.
struct Tensor {
  std::vector<std::int64_t> shape;
  std::vector<float> data;

  std::int64_t elements() const;
};

// "[4, 1, 28, 28]", for messages.
std::string shape_text(const std::vector<std::int64_t>& shape);

// A copy of a plug-in's output (dnn_abi.hpp).
Tensor to_tensor(const plugin::DnnOutput& output);

// A network the scorers run: an ONNX model (DnnNetwork, here) or a TorchScript model
// (TorchNetwork, eq/score/torch_plugin.hpp). Not thread-safe.
class Network {
 public:
  virtual ~Network() = default;
  // The model's file.
  virtual const std::string& path() const = 0;
  // "ONNX" or "TorchScript", for messages.
  virtual std::string format() const = 0;
  // Runs the network on `shape` (NCHW for images) floats at `input`, and returns the output
  // named `output_name` (the last output when empty). Throws eq::Error naming the model.
  virtual Tensor forward(const float* input, const std::vector<std::int64_t>& shape,
                         const std::string& output_name = "") = 0;
};

// One ONNX network. Not thread-safe; move-only.
class DnnNetwork : public Network {
 public:
  // Reads the model at `path` (cv::dnn::readNetFromONNX). Throws eq::Error naming the file:
  //   "cannot run the ONNX model 'm.onnx': the dnn plug-in eq_dnn.so was not found (...)"
  //   "cannot read the ONNX model 'm.onnx': <OpenCV's reason>"
  explicit DnnNetwork(const std::string& path, const DnnPlugin& plugin = dnn_plugin());

  const std::string& path() const override { return m_path; }
  std::string format() const override { return "ONNX"; }
  Tensor forward(const float* input, const std::vector<std::int64_t>& shape,
                 const std::string& output_name = "") override;

 private:
  struct Free {
    plugin::DnnFreeFn free;
    void operator()(plugin::DnnNet* net) const { free(net); }
  };

  std::string m_path;
  plugin::DnnForwardFn m_forward = nullptr;
  std::unique_ptr<plugin::DnnNet, Free> m_net;
};

}  // namespace eq
