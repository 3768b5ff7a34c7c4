#pragma once
// The C interface of the dnn plug-in, eq_dnn.so (eq_dnn.cpp).
//
// The tools do not link OpenCV's dnn module (about 12 ms more start-up and its own libraries,
// shared/reference/platform-notes.md): a scorer that runs an ONNX network loads this plug-in
// with dlopen when it is created (eq/score/dnn_plugin.hpp). Only plain C types cross the
// boundary: a network is an opaque handle, tensors are float arrays in row-major order with
// their shape, and errors come back as text. No function throws.
//
// Lifetimes: a network lives from eq_dnn_load to eq_dnn_free. The output of eq_dnn_forward
// belongs to the network and stays valid until its next forward pass or its freeing. A network
// is not thread-safe; distinct networks are independent.

#include <cstddef>
#include <cstdint>

namespace eq::plugin {

constexpr int kDnnAbiVersion = 1;
constexpr int kDnnMaxDims = 8;

struct DnnNet;  // opaque: a cv::dnn::Net and its last output

struct DnnOutput {
  int dims = 0;                     // number of dimensions, at most kDnnMaxDims
  std::int64_t shape[kDnnMaxDims];  // the output's shape, batch first
  const float* data = nullptr;      // shape[0] * ... * shape[dims-1] floats, row-major
};

struct DnnMessage {
  char text[1024] = {};  // why a call failed, one line
};

extern "C" {
// The plug-in's kDnnAbiVersion; the loader refuses a plug-in of another version.
int eq_dnn_abi_version();
// Reads the ONNX model at `path` (cv::dnn::readNetFromONNX, CPU back end). Returns nullptr and
// fills `message` when it cannot.
DnnNet* eq_dnn_load(const char* path, DnnMessage* message);
// Runs the network on a float input blob of `dims` dimensions with `shape` (NCHW for images)
// and fills `output` with the output named `output_name` (the network's last output when it
// is null or empty). Returns 0 on success, else nonzero with `message` filled.
int eq_dnn_forward(DnnNet* net, const float* input, const std::int64_t* shape, int dims,
                   const char* output_name, DnnOutput* output, DnnMessage* message);
// Frees a network from eq_dnn_load (nullptr is ignored).
void eq_dnn_free(DnnNet* net);
}

using DnnAbiVersionFn = int (*)();
using DnnLoadFn = DnnNet* (*)(const char*, DnnMessage*);
using DnnForwardFn = int (*)(DnnNet*, const float*, const std::int64_t*, int, const char*,
                             DnnOutput*, DnnMessage*);
using DnnFreeFn = void (*)(DnnNet*);

}  // namespace eq::plugin
