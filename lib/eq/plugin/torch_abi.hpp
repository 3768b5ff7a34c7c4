#pragma once
// The C interface of the TorchScript plug-in, eq_torch.so (eq_torch.cpp).
//
// libtorch is about 285 shared libraries and 120 MB of code: no tool links it. A scorer that runs
// a TorchScript model (torchscript:MODEL.pt) loads this plug-in with dlopen when it is created
// (eq/score/torch_plugin.hpp). As for the dnn plug-in (dnn_abi.hpp), only plain C types cross
// the boundary, outputs and messages reuse DnnOutput and DnnMessage, and no function throws.
//
// Threads: libtorch's intra-op pool is process-wide (OpenMP in Debian's build, whose thread count
// is per calling thread); eq_torch_forward sets the calling thread's count to the network's
// `threads` before each pass, so that N workers each running a network of 1 thread use N cores.
//
// Lifetimes: a network lives from eq_torch_load to eq_torch_free; the output of eq_torch_forward
// belongs to the network and stays valid until its next forward pass or its freeing. A network
// is not thread-safe; distinct networks are independent.

#include <cstdint>

#include "eq/plugin/dnn_abi.hpp"

namespace eq::plugin {

constexpr int kTorchAbiVersion = 1;

struct TorchNet;  // opaque: a torch::jit::Module, its device and its last output

extern "C" {
// The plug-in's kTorchAbiVersion; the loader refuses a plug-in of another version.
int eq_torch_abi_version();
// Reads the TorchScript file at `path` (torch::jit::load) onto `device` ("cpu", "cuda",
// "cuda:1"), to run with `threads` intra-op threads (>= 1). Returns nullptr and fills `message`
// when it cannot, e.g. for a CUDA device when libtorch was built without CUDA.
TorchNet* eq_torch_load(const char* path, const char* device, int threads, DnnMessage* message);
// Runs the module's forward() on one float tensor of `dims` dimensions with `shape` and fills
// `output` with its result: a tensor, or of a tuple or list the element whose decimal index is
// `output_name` (the last when null or empty), or of a dict the value of key `output_name`.
// Returns 0 on success, else nonzero with `message` filled.
int eq_torch_forward(TorchNet* net, const float* input, const std::int64_t* shape, int dims,
                     const char* output_name, DnnOutput* output, DnnMessage* message);
// Frees a network from eq_torch_load (nullptr is ignored).
void eq_torch_free(TorchNet* net);
}

using TorchLoadFn = TorchNet* (*)(const char*, const char*, int, DnnMessage*);
using TorchForwardFn = int (*)(TorchNet*, const float*, const std::int64_t*, int, const char*,
                               DnnOutput*, DnnMessage*);
using TorchFreeFn = void (*)(TorchNet*);

}  // namespace eq::plugin
