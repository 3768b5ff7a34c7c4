#pragma once
// Scorers that run a network: an ONNX model through OpenCV's dnn module (the dnn plug-in, loaded
// on first use: eq/score/dnn_plugin.hpp), as the -m argument onnx:MODEL.onnx[:PRE.json], or a
// TorchScript model through libtorch (the TorchScript plug-in: eq/score/torch_plugin.hpp), as
// torchscript:MODEL.pt[:PRE.json]. Both take the same pre-processing file and scorer kinds.
//
// The pre-processing file (eq/score/onnx_preprocessing.hpp; default: MODEL with its extension
// replaced by .json) says what the network is:
//   reference  s_i = cos(f(g_i . I), r): the network's output vector for each orbit element,
//              compared by cosine similarity with the reference vector r (in [-1, 1]; 0 for an
//              all-zero feature vector). The |G| elements go through one batched forward pass.
//   scalar     s_i = f(g_i . I): one number per element, the orbit batched likewise.
//   group      one forward pass of I on its canvas (element 0) gives activations a_j, j in
//              [0, |G|): the output's F * |G| channels (field-major) pooled by mean or max over
//              the F fields and the pixels; then s_i = a_{i^-1} (conventions section 3). For an
//              equivariant network the scores of g . I are exactly those of I permuted.
// Every output is checked against the group before it is used; one that does not fit is
// refused with what was expected and what came:
//   "the ONNX model 'm.onnx' gave an output of shape [1, 6] for one image of C4; expected
//    [1, 4 * F] or [1, 4 * F, H, W] (F regular fields of 4 channels, field-major)"
// The batch buffer is allocated once and reused across frames.
//
// The probe (NetworkSettings::probe, on by default; --no-probe): the first time the network is
// run at an input size, before its scores are used, it is checked on a generated probe image,
// square, at the network's input size (without one, at the canvas's larger side), whatever the
// frame's canvas.
//   group      the probe and its images under the elements of the model's group that are exact
//              on the pixel grid (the C4 or D4 subgroup of C4k / D4k, C2 or D2 of C4k+2 / ...):
//              a_j(h . P) must equal a_{h^-1 j}(P) within kProbeTolerance of the spread of
//              the a_j(P) (64 float32 ulps of max_j |a_j(P)| at least): a wrong element order,
//              a miscomputed mean or a non-square resize move them by a good part of it.
//              Cost: one forward pass of one image per exact element (4 for C4 and C8, 8 for
//              D4), once per input size and scorer.
//              Groups with elements off the grid: the directional probe, cut to its disk, turned
//              by the orbit's interpolation by r and by the element nearest 45 degrees; the
//              relabeling j -> k^-1 j that fits its activations best must be of an element k
//              within one step of the turn (no bound on the deviation: eq-check scorer
//              measures it). Catches j -> u j numberings, reversed orders, and activations that
//              do not move off the grid. Cost: 2 (C8) or 3 (C16) forward passes more.
//   reference, scalar
//              the probe's orbit batched must give, item by item, what each image alone gives
//              (within kBatchProbeTolerance of the outputs' largest magnitude). Cost: |G| forward
//              passes of one image, once per input size and scorer.
// A network that fails is refused (eq::Error, exit 2) with the measured deviation and the likely
// cause.
//
// Ties (Scorer::tie_floor): a network's scores are float32 arithmetic; two scores closer than a
// few float32 ulps of the largest magnitude, times the square root of the number of float32
// values reduced into one score, are the same score (man eq(7), "Ties of float networks").
#include <memory>
#include <string>
#include <vector>

#include "eq/score/dnn_plugin.hpp"
#include "eq/score/onnx_preprocessing.hpp"
#include "eq/score/scorer.hpp"

namespace eq {

// The model and pre-processing paths of an onnx: argument (without the "onnx:" prefix):
// "m.onnx:pre.json" when the text after the last ':' ends in ".json", else the whole text is
// the model and the pre-processing file is the model's path with ".json" for its extension.
struct OnnxSpec {
  std::string model;
  std::string preprocessing;
};
// `prefix` names the scorer in messages ("onnx", "torchscript").
OnnxSpec parse_onnx_spec(const std::string& text, const std::string& prefix = "onnx");

enum class NetworkFormat { onnx, torchscript };

// The probe's limit on the deviation: of a group network's activations, relative to their
// spread on the probe (max_j a_j - min_j a_j; with 64 float32 ulps of their largest magnitude
// allowed for round-off); of a batched network's outputs, relative to their largest magnitude.
constexpr double kProbeTolerance = 1e-2;
constexpr double kBatchProbeTolerance = 1e-4;

class OnnxScorer : public Scorer {
 public:
  // Reads the pre-processing file, then the model. Throws eq::Error.
  OnnxScorer(const std::string& model, const std::string& preprocessing);
  OnnxScorer(NetworkFormat format, const std::string& model, const std::string& preprocessing,
             const NetworkSettings& settings = {});

  // "onnx:<model path>" or "torchscript:<model path>".
  std::string name() const override;
  std::vector<double> score(const Orbit& orbit) override;
  // 4 * 2^-23 * sqrt(M) * max_i |s_i|, M the float32 values reduced into one score: the
  // network's input values of one image (C * H * W, which every output of a pooled network
  // sums over) plus the values reduced here: F * H' * W' output activations (group), the
  // feature vector's length (reference), 1 (scalar).
  double tie_floor(const std::vector<double>& scores) const override;

  const OnnxPreprocessing& preprocessing() const { return m_pre; }
  // The network's raw output for a batch of images (each pre-processed; all of one size).
  Tensor forward(const std::vector<const cv::Mat*>& images);
  // The group activations a_j of one image ("group" kind), pooled as the file says; throws
  // eq::Error when the output does not fit `group`.
  std::vector<double> activations(const cv::Mat& image, const Group& group);
  // Runs the probe (above) for images of the canvas size and type of `orbit`, unless done
  // already for that input size; throws eq::Error when the network fails it.
  void probe(const Orbit& orbit);

 private:
  void check_group(const Group& group) const;
  std::vector<double> pool(const Tensor& out, const Group& group, bool field_major) const;
  void probe_group(const Orbit& orbit);
  void probe_interpolated(const Orbit& orbit, int side);
  void probe_batch(const Orbit& orbit);
  std::string probe_hint() const;
  std::string model_text() const;

  OnnxPreprocessing m_pre;
  std::unique_ptr<Network> m_network;
  NetworkFormat m_format = NetworkFormat::onnx;
  bool m_probe = true;
  std::vector<cv::Size> m_probed;  // input sizes probed
  double m_item = 0;               // input floats of one image of the last forward pass
  double m_reduced = 1;            // M of tie_floor, from the last score()
  std::vector<float> m_batch;
};

// The scorer of an onnx: or torchscript: argument (`text` without the prefix).
std::unique_ptr<Scorer> make_onnx_scorer(const std::string& text,
                                         const NetworkSettings& settings = {});
std::unique_ptr<Scorer> make_torchscript_scorer(const std::string& text,
                                                const NetworkSettings& settings = {});

// The probe image for a canvas of `size` and OpenCV `type`: three off-centre blobs of different
// brightness and size (no symmetry of the square) over faint deterministic noise, spanning the
// type's range (0-255, 0-65535, 0-1).
cv::Mat probe_image(cv::Size size, int type);
// The probe of the elements off the grid: the same blobs at half their brightness over a ramp
// brighter towards 30 degrees (as displayed), no noise (resampling would smooth it, and a
// network sees that): its pose shows at every angle, and under a half turn it is far from
// itself.
cv::Mat directional_probe_image(cv::Size size, int type);

}  // namespace eq
