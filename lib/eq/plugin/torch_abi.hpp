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
//
// Training (version 2): eq_torch_train builds a network of one of the kinds below as a
// TorchScript module (its source compiled by libtorch, its parameters registered on it), trains
// it on the CPU with the canonicalization prior and hands back the saved module (the bytes of a
// torch.jit.save archive, which torch.jit.load and eq_torch_load read). The networks and the
// loop are described in eq/plugin/torch/network.hpp and eq/plugin/torch/train.hpp.

#include <cstdint>

#include "eq/plugin/dnn_abi.hpp"

namespace eq::plugin {

constexpr int kTorchAbiVersion = 2;

// What eq_torch_train builds.
enum TorchNetworkKind : int {
  // A group-equivariant CNN: a lifting convolution and group convolutions of regular fields,
  // ReLU, max pooling, a global pool over pixels and a group-equivariant linear map to one
  // regular field: |G| activations a_j per image (eq-tools' "group" kind).
  kTorchGroupNetwork = 0,
  // A plain CNN to a feature vector, scored by cosine similarity with a learned reference
  // vector (eq-tools' "reference" kind).
  kTorchReferenceNetwork = 1,
};

struct TorchTrainSpec {
  int kind = kTorchGroupNetwork;
  int rotations = 4;  // N of C_N or D_N
  int dihedral = 0;   // 1 for D_N
  int channels = 1;   // one input image: channels x height x width floats
  int height = 1;
  int width = 1;
  int layers = 3;           // convolution layers, >= 1; a max pool follows each but the last
  int kernel = 5;           // odd filter side
  int width_per_layer = 8;  // group: regular fields per layer; reference: channels per layer
  int features = 16;        // reference: length of the feature vector
  int pool_max = 0;         // the global pool over pixels: 1 max, 0 mean
  int pooled = 1;           // group: 0 returns the last layer's fields (B, F |G|, H', W') instead
  int epochs = 20;          // >= 0; 0 saves the seeded initial network
  int batch = 32;           // images per step
  double learning_rate = 3e-3;  // Adam's, decayed to 0 by a half cosine over the run
  double weight_decay = 0;      // decoupled (AdamW), per step: w -= lr * weight_decay * w
  double logit_scale = 10;      // reference: the loss's logits are logit_scale * cos
  std::uint64_t seed = 1;       // the initial weights and the order of the batches
  int threads = 1;              // intra-op threads
  int checkpoints = 0;          // 1: the progress callback gets the module after every epoch
};

struct TorchTrainData {
  // images * per_image items of channels * height * width floats (NCHW), item-major: for the
  // group kind one item per image, for the reference kind the image's orbit in element order.
  const float* inputs = nullptr;
  std::int64_t images = 0;
  int per_image = 1;
  // Per image: the element whose score should be the largest (null: 0, the identity, for all).
  const int* targets = nullptr;
  // Per image: nonzero when it is held out of training (null: none is).
  const unsigned char* held_out = nullptr;
};

struct TorchTrainProgress {
  int epoch = 0;  // epochs done
  int epochs = 0;
  int epoch_ended = 0;  // 1 when this call ends an epoch (else it follows a batch)
  std::int64_t steps_done = 0;
  std::int64_t steps_total = 0;
  double loss = 0;  // the mean training loss of the last epoch ended (NaN before the first)
  double train_identity_rate = 0;     // of the last epoch ended, NaN before; see below
  double held_out_identity_rate = 0;  // NaN before the first epoch's end or with none held out
  double seconds = 0;                 // since training started
  // With checkpoints, at an epoch's end: the module saved after it (valid during the call).
  const char* model = nullptr;
  std::int64_t model_size = 0;
  const float* reference = nullptr;  // reference kind: the reference vector (features floats)
};
// Called after every step and at every epoch's end; nonzero stops the training (the result's
// status is then kTorchTrainStopped).
using TorchProgressFn = int (*)(void* context, const TorchTrainProgress* progress);

enum TorchTrainStatus : int { kTorchTrainDone = 0, kTorchTrainStopped = 1, kTorchTrainFailed = 2 };

struct TorchTrainResult {
  int status = kTorchTrainFailed;
  int epochs_done = 0;
  double loss = 0;  // the mean training loss of the last epoch (NaN for 0 epochs)
  // Fractions of images whose identity (their target) scores strictly highest, in eval mode
  // after training: of the training part and of the held-out part (NaN for none).
  double train_identity_rate = 0;
  double held_out_identity_rate = 0;
  std::int64_t parameters = 0;  // learned numbers (the reference vector included)
  const char* model = nullptr;  // the saved module (owned by the TorchTrained handle)
  std::int64_t model_size = 0;
  const float* reference = nullptr;  // reference kind: `features` floats
};

struct TorchTrained;  // opaque: the trained module and its saved bytes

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
// 1 when the module was saved in training mode (it is run in eval mode all the same), else 0.
int eq_torch_saved_in_training_mode(const TorchNet* net);
// Builds and trains a network (see TorchTrainSpec); fills `result` and returns the handle that
// owns its bytes, or, when the training fails (a bad spec, a loss that is not finite), returns
// nullptr with `result->status` kTorchTrainFailed and `message` filled. A run stopped by
// `progress` returns nullptr with status kTorchTrainStopped (no model; the checkpoints were
// handed to `progress`).
TorchTrained* eq_torch_train(const TorchTrainSpec* spec, const TorchTrainData* data,
                             TorchProgressFn progress, void* context, TorchTrainResult* result,
                             DnnMessage* message);
// Frees a handle from eq_torch_train (nullptr is ignored).
void eq_torch_trained_free(TorchTrained* trained);
}

using TorchLoadFn = TorchNet* (*)(const char*, const char*, int, DnnMessage*);
using TorchForwardFn = int (*)(TorchNet*, const float*, const std::int64_t*, int, const char*,
                               DnnOutput*, DnnMessage*);
using TorchFreeFn = void (*)(TorchNet*);
using TorchSavedInTrainingFn = int (*)(const TorchNet*);
using TorchTrainFn = TorchTrained* (*)(const TorchTrainSpec*, const TorchTrainData*,
                                       TorchProgressFn, void*, TorchTrainResult*, DnnMessage*);
using TorchTrainedFreeFn = void (*)(TorchTrained*);

}  // namespace eq::plugin
