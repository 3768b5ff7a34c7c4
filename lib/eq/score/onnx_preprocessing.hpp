#pragma once
// The pre-processing file of an ONNX scorer: how an orbit element becomes the network's input,
// and how the network's output becomes scores (man eq(7), "ONNX pre-processing files").
//
// A JSON object, every key checked (unknown keys, wrong types and out-of-range values are
// refused, naming the file, the key and the bad value):
//   kind         "reference": the network maps each image to a feature vector, compared by
//                cosine similarity with `reference`; the orbit is scored in one batched forward
//                pass of |G| images. "scalar": the network gives one score per image, the orbit
//                batched likewise. "group": the network gives |G| group activations a_j for one
//                image (element 0, the input on its canvas): one forward pass per frame, scores
//                s_i = a_{i^-1} (conventions section 3).                            (required)
//   group        the group the network was made for, "C4"; the orbit's group must be it.
//                Required for "group", optional otherwise.
//   input_size   [W, H]: each image is resized to it; absent: fed at the canvas size.
//   resize       "area" (default), "linear" or "nearest": cv::resize's interpolation.
//   channels     "grey" ("gray"), "rgb" or "bgr": the network's input channels. Grey from
//                colour is 0.299 R + 0.587 G + 0.114 B; alpha is dropped; grey input is
//                repeated for rgb/bgr.                                              (required)
//   scale        x = (v * scale - mean[c]) / std[c] for a raw sample v; by default 1/255 for
//                8-bit, 1/65535 for 16-bit and 1 for float images.
//   mean, std    one number, or one per input channel (defaults 0 and 1; std values > 0).
//   layout       "nchw" (the only layout, the default).
//   reference    "reference" kind only: the reference vector, an array of numbers or the name
//                of a file (relative to this file's folder) holding a JSON array or numbers
//                separated by white space or commas. Not all zero.
//   output       the name of the output to read (default: the network's last output); for a
//                TorchScript model that returns a tuple or list, its index (a number or the
//                decimal text of one), for one that returns a dict, its key.
//   fields       "group" kind only: F, the number of regular fields; the output must have
//                F * |G| channels, field-major (channel f * |G| + j is element j of field f).
//                Default: whatever multiple of |G| the output has.
//   pool         "group" kind only: "mean" (default) or "max", over fields and pixels.

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <vector>

#include "eq/group.hpp"

namespace eq {

enum class OnnxKind { reference, scalar, group };
std::string to_string(OnnxKind kind);

enum class OnnxChannels { grey, rgb, bgr };

struct OnnxPreprocessing {
  std::string path;  // the file it was read from, for messages
  OnnxKind kind = OnnxKind::scalar;
  std::optional<Group> group;
  std::optional<cv::Size> input_size;
  int resize = cv::INTER_AREA;  // a cv::InterpolationFlags value
  OnnxChannels channels = OnnxChannels::grey;
  std::optional<double> scale;
  std::vector<double> mean;  // one per input channel
  std::vector<double> std;   // one per input channel
  std::vector<double> reference;
  std::string output;
  std::optional<int> fields;
  bool pool_max = false;

  int input_channels() const { return channels == OnnxChannels::grey ? 1 : 3; }
};

// Parses and validates the document `json`, read from `path` (reference files are found
// relative to its folder). Throws eq::Error naming the file, the key and the bad value.
OnnxPreprocessing parse_onnx_preprocessing(const nlohmann::json& json, const std::string& path);
// Reads the file at `path` and parses it. Throws eq::Error.
OnnxPreprocessing read_onnx_preprocessing(const std::string& path);

// The size images are fed at for a canvas of `canvas` pixels.
cv::Size onnx_input_size(const OnnxPreprocessing& pre, cv::Size canvas);

// Writes `image` (8-bit, 16-bit or float, 1 to 4 channels in the file's order) as
// input_channels() planes of onnx_input_size() floats, channel-major (one NCHW batch item),
// to `out`, which must hold that many floats.
void onnx_preprocess(const cv::Mat& image, const OnnxPreprocessing& pre, float* out);

}  // namespace eq
