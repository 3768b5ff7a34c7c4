#pragma once
// Scorers that run an ONNX network through OpenCV's dnn module (the dnn plug-in, loaded on first
// use: eq/score/dnn_plugin.hpp), as the -m argument onnx:MODEL.onnx or onnx:MODEL.onnx:PRE.json.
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
OnnxSpec parse_onnx_spec(const std::string& text);

class OnnxScorer : public Scorer {
 public:
  // Reads the pre-processing file, then the model. Throws eq::Error.
  OnnxScorer(const std::string& model, const std::string& preprocessing);

  // "onnx:<model path>".
  std::string name() const override { return "onnx:" + m_network.path(); }
  std::vector<double> score(const Orbit& orbit) override;

  const OnnxPreprocessing& preprocessing() const { return m_pre; }
  // The network's raw output for a batch of images (each pre-processed; all of one size).
  Tensor forward(const std::vector<const cv::Mat*>& images);
  // The group activations a_j of one image ("group" kind), pooled as the file says; throws
  // eq::Error when the output does not fit `group`.
  std::vector<double> activations(const cv::Mat& image, const Group& group);

 private:
  void check_group(const Group& group) const;

  OnnxPreprocessing m_pre;
  DnnNetwork m_network;
  std::vector<float> m_batch;
};

// The scorer of an onnx: argument (`text` without the prefix).
std::unique_ptr<Scorer> make_onnx_scorer(const std::string& text);

}  // namespace eq
