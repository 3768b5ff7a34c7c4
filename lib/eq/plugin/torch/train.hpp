#pragma once
// The training loop of eq_torch_train (eq/plugin/torch_abi.hpp), on the CPU.
//
// The loss is the canonicalization prior (Kaba et al. 2023, Mondal et al. 2023): the softmax
// cross-entropy of the network's logits with the target as the class, for each training image
//   group      logits = the activations a_j (B, |G|); for an upright image the target is 0
//              (its identity element scores s_0 = a_0 highest)
//   reference  logits = logit_scale * cos(f(g_i . I), r) over the image's orbit (B, |G|)
// averaged over a batch. The images that are not held out are visited in a new order every
// epoch (a Fisher-Yates shuffle driven by splitmix64 of the seed and the epoch), in batches
// of `batch` (the last one smaller), and every batch is one step of AdamW (Adam, decoupled
// weight decay) whose learning rate falls from `learning_rate` to 0 along a half cosine over
// all steps. The initial weights come from torch's generator seeded with `seed`.
//
// Deterministic: the same spec, data, seed and thread count give the same weights bit for bit
// and the same saved bytes (libtorch's CPU kernels reduce in a fixed order for a fixed thread
// count; the archive holds no time stamps and is written through a stream, whose archive
// name is always "archive").
//
// Identity rate: the fraction of images whose target logit is strictly the largest; during
// training that of the training batches as they were scored (before their step), at the end
// that of both parts in eval mode.
//
// A loss that is not a finite number stops the run (status failed, naming the epoch and step).

#include <torch/script.h>

#include <string>
#include <vector>

#include "eq/plugin/torch_abi.hpp"

namespace eq::plugin::torch_net {

struct Trained {
  torch::jit::Module module;
  int status = kTorchTrainFailed;
  int epochs_done = 0;
  double loss = 0;
  double train_identity_rate = 0;
  double held_out_identity_rate = 0;
  std::int64_t parameters = 0;
  std::string bytes;             // status done: the module saved (eval mode)
  std::vector<float> reference;  // reference kind
  std::string message;           // status failed: why
};

// Trains; never throws for a bad loss (status failed) or a stop asked for by `progress`
// (status stopped, no bytes); throws std::exception for a bad spec or data.
Trained train(const TorchTrainSpec& spec, const TorchTrainData& data, TorchProgressFn progress,
              void* context);

// The module saved to a torch.jit.save archive (in eval mode; the module is left in the mode
// it was in).
std::string save_bytes(torch::jit::Module& module);

}  // namespace eq::plugin::torch_net
