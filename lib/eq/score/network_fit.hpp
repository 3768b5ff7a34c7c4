#pragma once
// eq-fit's networks (eq-fit(1) --network): a canonicalization network trained on upright images
// with the canonicalization prior, written as a TorchScript model and its pre-processing file,
// for -m torchscript:MODEL.pt in every tool.
//
//   gcnn    a group-equivariant CNN for the orbit's group (kind "group": |G| activations from
//           one forward pass of the canvas; eq/plugin/torch/network.hpp)
//   refcnn  a plain CNN whose feature vector is compared with a learned reference vector by
//           cosine similarity (kind "reference": the orbit batched)
// The training runs in the TorchScript plug-in (eq/plugin/torch_abi.hpp, loaded only here), on
// the CPU; this side reads the images and writes the files.
//
// The images (eq/score/fit_inputs.hpp) are placed on their canvas as the scoring tool will
// place them (the orbit options), and pre-processed exactly as the scorer pre-processes them
// (eq/score/onnx_preprocessing.hpp): resized (area) to the input size S x S, as grey or RGB,
// scaled to [0, 1], then standardized per channel by the training images' mean and standard
// deviation, which the pre-processing file records. For refcnn every element of the orbit is
// pre-processed so (|G| images per training image). They are kept in memory as floats:
// images * C * S * S * 4 bytes (times |G| for refcnn); more than kMaxTrainingBytes is refused.
//
// The held-out split is eq-fit's (fit.hpp, is_held_out); the report gives both identity rates.
// Files are written whole or not at all: the model and then the pre-processing file, each to a
// temporary name renamed into place, only once the training ended (or, with checkpoints, after
// every epoch). A loss that is not finite, too few images, and an interrupted run (SIGINT,
// SIGTERM) write nothing (with checkpoints: the last epoch's files stay, and the message says
// so).

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "eq/io/frame.hpp"
#include "eq/orbit.hpp"
#include "eq/score/fit_inputs.hpp"

namespace eq {

enum class NetworkKind { gcnn, refcnn };
NetworkKind parse_network_kind(const std::string& name);
std::string to_string(NetworkKind kind);

constexpr std::uint64_t kMaxTrainingBytes = std::uint64_t(4) << 30;

struct NetworkFitOptions {
  NetworkKind kind = NetworkKind::gcnn;
  int input_size = 0;     // S; 0: the first image's canvas side, at most kDefaultInputSize
  std::string channels;   // "grey", "rgb", "bgr"; empty: grey for grey images, else rgb
  int layers = 3;         // convolution layers
  int kernel = 5;         // filter side, odd
  int width = 0;          // gcnn: regular fields per layer; refcnn: channels; 0: see width_for
  int features = 16;      // refcnn: length of the feature vector
  bool pool_max = false;  // the global pool over pixels: max, else mean
  int epochs = 30;
  int batch = 32;
  double learning_rate = 3e-3;
  double weight_decay = 0;
  double logit_scale = 10;  // refcnn
  double held_out = 0.2;    // fraction, in [0, 1)
  std::uint64_t seed = 1;
  int threads = 1;           // intra-op threads of the training
  bool checkpoints = false;  // write the files after every epoch
  bool progress = true;      // the progress line, on a terminal only

  static constexpr int kDefaultInputSize = 64;

  // Throws eq::UsageError naming the bad value.
  void validate() const;
  // The width used for a group of `order` elements: `width` when given, else for gcnn
  // max(2, ceil(32 / order)) fields (about 32 channels), for refcnn 16 channels.
  int width_for(int order) const;
};

// Reads the images, trains, writes `model_path` and `preprocessing_path`, and returns the
// report (eq-fit(1)): sizes, options, loss, identity rates, parameters, time. Throws
// eq::Error for bad or too few images, a training that fails, or an interrupt; eq::UsageError
// for options that do not fit.
nlohmann::json fit_network(const FitInputs& inputs, const io::Limits& limits, const OrbitSpec& spec,
                           const NetworkFitOptions& options, const std::string& model_path,
                           const std::string& preprocessing_path);

// The pre-processing file's path for a model path: the model's with ".json" for its extension
// (where -m torchscript:MODEL.pt looks for it).
std::string default_preprocessing_path(const std::string& model_path);

}  // namespace eq
