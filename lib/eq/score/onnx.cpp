#include "eq/score/onnx.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "eq/error.hpp"

namespace eq {
namespace {

bool ends_with(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

double cosine(const float* feature, const std::vector<double>& reference) {
  double dot = 0, ff = 0, rr = 0;
  for (std::size_t k = 0; k < reference.size(); ++k) {
    dot += double(feature[k]) * reference[k];
    ff += double(feature[k]) * double(feature[k]);
    rr += reference[k] * reference[k];
  }
  // An all-zero feature vector points nowhere: similarity 0 rather than 0/0.
  return ff > 0 ? dot / std::sqrt(ff * rr) : 0.0;
}

}  // namespace

OnnxSpec parse_onnx_spec(const std::string& text) {
  if (text.empty()) {
    throw UsageError("the scorer onnx: needs a model, as in onnx:MODEL.onnx");
  }
  OnnxSpec spec;
  const auto colon = text.rfind(':');
  if (colon != std::string::npos && ends_with(text, ".json")) {
    spec.model = text.substr(0, colon);
    spec.preprocessing = text.substr(colon + 1);
    if (spec.model.empty()) {
      throw UsageError("the scorer onnx:" + text + " names no model before " +
                       quote(spec.preprocessing));
    }
  } else {
    spec.model = text;
    spec.preprocessing = std::filesystem::path(text).replace_extension(".json").string();
  }
  return spec;
}

OnnxScorer::OnnxScorer(const std::string& model, const std::string& preprocessing)
    : m_pre(read_onnx_preprocessing(preprocessing)), m_network(model) {}

void OnnxScorer::check_group(const Group& group) const {
  if (m_pre.group && !(*m_pre.group == group)) {
    throw Error("the ONNX model " + quote(m_network.path()) + " was made for " +
                m_pre.group->name() + " (its pre-processing file " + quote(m_pre.path) +
                " says so), but the orbit is of " + group.name() + "; use -g " +
                m_pre.group->name());
  }
}

Tensor OnnxScorer::forward(const std::vector<const cv::Mat*>& images) {
  const cv::Size size = onnx_input_size(m_pre, images.front()->size());
  const auto item =
      static_cast<std::size_t>(m_pre.input_channels()) * static_cast<std::size_t>(size.area());
  m_batch.resize(images.size() * item);  // keeps its capacity from frame to frame
  for (std::size_t b = 0; b < images.size(); ++b) {
    onnx_preprocess(*images[b], m_pre, m_batch.data() + b * item);
  }
  return m_network.forward(
      m_batch.data(),
      {static_cast<std::int64_t>(images.size()), m_pre.input_channels(), size.height, size.width},
      m_pre.output);
}

std::vector<double> OnnxScorer::activations(const cv::Mat& image, const Group& group) {
  const Tensor out = forward({&image});
  const std::int64_t n = group.order();
  const std::string g = std::to_string(n);
  const bool channels_fit = out.shape.size() >= 2 && out.shape.size() <= 4 && out.shape[0] == 1 &&
                            out.shape[1] % n == 0 && out.shape[1] > 0 &&
                            (!m_pre.fields || out.shape[1] == *m_pre.fields * n);
  if (!channels_fit) {
    const std::string c = m_pre.fields ? std::to_string(*m_pre.fields * n) : g + " * F";
    const std::string fields = m_pre.fields
                                   ? std::to_string(*m_pre.fields) + " regular field" +
                                         (*m_pre.fields == 1 ? "" : "s") + " of " + g + " channels"
                                   : "F regular fields of " + g + " channels";
    throw Error("the ONNX model " + quote(m_network.path()) + " gave an output of shape " +
                shape_text(out.shape) + " for one image of " + group.name() + "; expected [1, " +
                c + "] or [1, " + c + ", H, W] (" + fields + ", field-major)");
  }
  const std::int64_t fields = out.shape[1] / n;
  const std::int64_t pixels = out.elements() / out.shape[1];
  std::vector<double> a(static_cast<std::size_t>(n));
  for (std::int64_t j = 0; j < n; ++j) {
    double sum = 0, best = -INFINITY;
    for (std::int64_t f = 0; f < fields; ++f) {
      const float* channel = out.data.data() + (f * n + j) * pixels;
      for (std::int64_t p = 0; p < pixels; ++p) {
        sum += channel[p];
        best = std::max(best, double(channel[p]));
      }
    }
    a[static_cast<std::size_t>(j)] = m_pre.pool_max ? best : sum / double(fields * pixels);
  }
  return a;
}

std::vector<double> OnnxScorer::score(const Orbit& orbit) {
  const Group& group = orbit.group();
  check_group(group);
  const int n = orbit.size();
  std::vector<double> scores(static_cast<std::size_t>(n));
  if (m_pre.kind == OnnxKind::group) {
    const std::vector<double> a = activations(orbit.canvas_image(), group);
    for (int i = 0; i < n; ++i) {
      scores[static_cast<std::size_t>(i)] = a[static_cast<std::size_t>(group.inverse(i))];
    }
    check_scores(scores, n, "the ONNX model " + quote(m_network.path()));
    return scores;
  }
  std::vector<const cv::Mat*> images;
  for (int i = 0; i < n; ++i) {
    images.push_back(&orbit.element(i));
  }
  const Tensor out = forward(images);
  const bool reference = m_pre.kind == OnnxKind::reference;
  const auto per_image = static_cast<std::int64_t>(reference ? m_pre.reference.size() : 1);
  if (out.shape.empty() || out.shape[0] != n || out.elements() != n * per_image) {
    const std::string g = std::to_string(n);
    const std::string expected =
        reference ? "[" + g + ", " + std::to_string(per_image) +
                        "] (one feature vector per image, as long as the reference vector of " +
                        quote(m_pre.path) + ")"
                  : "[" + g + "] or [" + g + ", 1] (one score per image)";
    throw Error("the ONNX model " + quote(m_network.path()) + " gave an output of shape " +
                shape_text(out.shape) + " for a batch of " + g + " images; expected " + expected);
  }
  for (int i = 0; i < n; ++i) {
    const float* item = out.data.data() + i * per_image;
    scores[static_cast<std::size_t>(i)] = reference ? cosine(item, m_pre.reference) : item[0];
  }
  check_scores(scores, n, "the ONNX model " + quote(m_network.path()));
  return scores;
}

std::unique_ptr<Scorer> make_onnx_scorer(const std::string& text) {
  const OnnxSpec spec = parse_onnx_spec(text);
  return std::make_unique<OnnxScorer>(spec.model, spec.preprocessing);
}

}  // namespace eq
