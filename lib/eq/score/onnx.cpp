#include "eq/score/onnx.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <sstream>

#include "eq/error.hpp"
#include "eq/score/torch_plugin.hpp"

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

constexpr double kFloatEpsilon = 1.0 / double(1 << 23);  // float32's ulp at 1, 2^-23

std::string number_text(double x) {
  std::ostringstream out;
  out.precision(3);
  out << x;
  return out.str();
}

std::unique_ptr<Network> open_network(NetworkFormat format, const std::string& model,
                                      const NetworkSettings& settings) {
  if (format == NetworkFormat::torchscript) {
    return std::make_unique<TorchNetwork>(model, settings.device, settings.threads);
  }
  if (settings.device != "cpu") {
    throw Error("--device " + settings.device + ": ONNX models run on the CPU only (OpenCV " +
                "4.6's dnn module here has no CUDA back end); use --device cpu, or a " +
                "TorchScript model (torchscript:MODEL.pt)");
  }
  return std::make_unique<DnnNetwork>(model);
}

// The largest |x| of `values` (0 for none; infinity when one is not a finite number).
double magnitude(const std::vector<double>& values) {
  double m = 0;
  for (const double v : values) {
    m = std::isfinite(v) ? std::max(m, std::abs(v)) : INFINITY;
  }
  return m;
}

// |x - y|, infinity when either is not a finite number (a NaN must not compare as small).
double gap(double x, double y) {
  return std::isfinite(x) && std::isfinite(y) ? std::abs(x - y) : INFINITY;
}

}  // namespace

OnnxSpec parse_onnx_spec(const std::string& text, const std::string& prefix) {
  if (text.empty()) {
    throw UsageError("the scorer " + prefix + ": needs a model, as in " + prefix + ":MODEL." +
                     (prefix == "onnx" ? "onnx" : "pt"));
  }
  OnnxSpec spec;
  const auto colon = text.rfind(':');
  if (colon != std::string::npos && ends_with(text, ".json")) {
    spec.model = text.substr(0, colon);
    spec.preprocessing = text.substr(colon + 1);
    if (spec.model.empty()) {
      throw UsageError("the scorer " + prefix + ":" + text + " names no model before " +
                       quote(spec.preprocessing));
    }
  } else {
    spec.model = text;
    spec.preprocessing = std::filesystem::path(text).replace_extension(".json").string();
  }
  return spec;
}

OnnxScorer::OnnxScorer(const std::string& model, const std::string& preprocessing)
    : OnnxScorer(NetworkFormat::onnx, model, preprocessing) {}

OnnxScorer::OnnxScorer(NetworkFormat format, const std::string& model,
                       const std::string& preprocessing, const NetworkSettings& settings)
    : m_pre(read_onnx_preprocessing(preprocessing)),
      m_network(open_network(format, model, settings)),
      m_format(format),
      m_probe(settings.probe) {}

std::string OnnxScorer::name() const {
  return (m_format == NetworkFormat::onnx ? "onnx:" : "torchscript:") + m_network->path();
}

std::string OnnxScorer::model_text() const {
  return "the " + m_network->format() + " model " + quote(m_network->path());
}

void OnnxScorer::check_group(const Group& group) const {
  if (m_pre.group && !(*m_pre.group == group)) {
    throw Error(model_text() + " was made for " + m_pre.group->name() +
                " (its pre-processing file " + quote(m_pre.path) +
                " says so), but the orbit is of " + group.name() + "; use -g " +
                m_pre.group->name());
  }
}

Tensor OnnxScorer::forward(const std::vector<const cv::Mat*>& images) {
  const cv::Size size = onnx_input_size(m_pre, images.front()->size());
  const auto item =
      static_cast<std::size_t>(m_pre.input_channels()) * static_cast<std::size_t>(size.area());
  m_batch.resize(images.size() * item);  // keeps its capacity from frame to frame
  m_item = static_cast<double>(item);
  for (std::size_t b = 0; b < images.size(); ++b) {
    onnx_preprocess(*images[b], m_pre, m_batch.data() + b * item);
  }
  try {
    return m_network->forward(
        m_batch.data(),
        {static_cast<std::int64_t>(images.size()), m_pre.input_channels(), size.height, size.width},
        m_pre.output);
  } catch (const Error& e) {
    const std::string what = e.what();
    if (what.find("channels") == std::string::npos) {
      throw;
    }
    // A network of another number of input channels: what the pre-processing file feeds it.
    const char* channels = m_pre.channels == OnnxChannels::grey  ? "grey"
                           : m_pre.channels == OnnxChannels::rgb ? "rgb"
                                                                 : "bgr";
    throw Error(what + " (the pre-processing file " + quote(m_pre.path) + " feeds " +
                std::to_string(m_pre.input_channels()) + " channel" +
                (m_pre.input_channels() == 1 ? "" : "s") + ": \"channels\": \"" + channels + "\")");
  }
}

std::vector<double> OnnxScorer::pool(const Tensor& out, const Group& group,
                                     bool field_major) const {
  const std::int64_t n = group.order();
  const std::int64_t fields = out.shape[1] / n;
  const std::int64_t pixels = out.elements() / out.shape[1];
  std::vector<double> a(static_cast<std::size_t>(n));
  for (std::int64_t j = 0; j < n; ++j) {
    double sum = 0, best = -INFINITY;
    for (std::int64_t f = 0; f < fields; ++f) {
      const std::int64_t c = field_major ? f * n + j : j * fields + f;
      const float* channel = out.data.data() + c * pixels;
      for (std::int64_t p = 0; p < pixels; ++p) {
        sum += channel[p];
        best = std::max(best, double(channel[p]));
      }
    }
    a[static_cast<std::size_t>(j)] = m_pre.pool_max ? best : sum / double(fields * pixels);
  }
  return a;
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
    throw Error(model_text() + " gave an output of shape " + shape_text(out.shape) +
                " for one image of " + group.name() + "; expected [1, " + c + "] or [1, " + c +
                ", H, W] (" + fields + ", field-major)");
  }
  m_reduced = m_item + double(out.elements() / n);
  return pool(out, group, true);
}

namespace {

// The probes' pixels: the blobs, and faint noise (textured) or a ramp (directional).
cv::Mat probe_pixels(cv::Size size, int type, bool directional) {
  cv::Mat grey(size, CV_64F);
  const double w = size.width, h = size.height, s = std::max(1.0, std::min(w, h));
  struct Blob {
    double x, y, sigma, peak;
  };
  // Positions as fractions of the size: no quarter turn or mirror maps the set onto itself.
  const Blob blobs[] = {{0.30, 0.24, 0.10, 1.0}, {0.71, 0.40, 0.07, 0.6}, {0.44, 0.77, 0.13, 0.35}};
  std::uint32_t state = 12345u;
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      double v = 0;
      for (const Blob& b : blobs) {
        const double dx = (x + 0.5) / w - b.x, dy = (y + 0.5) / h - b.y;
        v += b.peak * std::exp(-(dx * dx + dy * dy) * s * s / (2 * b.sigma * b.sigma * s * s));
      }
      state = state * 1664525u + 1013904223u;  // a fixed LCG: the same probe on every run
      if (directional) {
        // Brighter towards 30 degrees (as displayed) from the centre: a first harmonic that
        // no turn but the identity leaves in place.
        const double ux = (x + 0.5) / w - 0.5, uy = 0.5 - (y + 0.5) / h;
        v = 0.5 * v + 0.5 * (0.5 + 0.8660254037844386 * ux + 0.5 * uy);
      } else {
        v += 0.05 * double(state >> 8) / double(1u << 24);
      }
      grey.at<double>(y, x) = std::min(1.0, std::max(0.0, v));
    }
  }
  const int depth = CV_MAT_DEPTH(type);
  const double range = depth == CV_8U ? 255.0 : depth == CV_16U ? 65535.0 : 1.0;
  std::vector<cv::Mat> planes(static_cast<std::size_t>(CV_MAT_CN(type)));
  for (std::size_t c = 0; c < planes.size(); ++c) {
    // Each channel a little different, so that a channel order is seen too; alpha opaque.
    const double gain = c == 3 ? 0.0 : 1.0 - 0.15 * double(c);
    const double offset = c == 3 ? 1.0 : 0.0;
    grey.convertTo(planes[c], depth, range * gain, range * offset);
  }
  cv::Mat image;
  cv::merge(planes, image);
  return image;
}

}  // namespace

cv::Mat probe_image(cv::Size size, int type) {
  return probe_pixels(size, type, false);
}

cv::Mat directional_probe_image(cv::Size size, int type) {
  return probe_pixels(size, type, true);
}

void OnnxScorer::probe(const Orbit& orbit) {
  const cv::Size size = onnx_input_size(m_pre, orbit.canvas_image().size());
  if (!m_probe || std::find(m_probed.begin(), m_probed.end(), size) != m_probed.end()) {
    return;
  }
  if (m_pre.kind == OnnxKind::group) {
    probe_group(orbit);
  } else {
    probe_batch(orbit);
  }
  m_probed.push_back(size);
}

namespace {

// h . P, exactly, for an element that permutes the grid of a square image: mirror x first,
// then quarter turns counter-clockwise as displayed.
cv::Mat turn_exactly(const cv::Mat& image, const Group& group, int h) {
  cv::Mat turned;
  if (group.element(h).mirror) {
    cv::flip(image, turned, 1);  // into a new buffer: `image` stays as it is
  } else {
    turned = image;
  }
  for (int q = 0; q < group.quarter_turns(h); ++q) {
    cv::Mat next;
    cv::rotate(turned, next, cv::ROTATE_90_COUNTERCLOCKWISE);
    turned = next;
  }
  return turned;
}

// max_j |b_j - a_{k^-1 j}|: how far b is from a moved as the regular representation moves it
// under element k (an equivariant network's a(k . P) is that).
double deviation_as(const std::vector<double>& b, const std::vector<double>& a, const Group& group,
                    int k) {
  double worst = 0;
  for (int j = 0; j < group.order(); ++j) {
    worst = std::max(worst, gap(b[static_cast<std::size_t>(j)],
                                a[static_cast<std::size_t>(group.compose(group.inverse(k), j))]));
  }
  return worst;
}

double spread_of(const std::vector<double>& a) {
  return *std::max_element(a.begin(), a.end()) - *std::min_element(a.begin(), a.end());
}

}  // namespace

std::string OnnxScorer::probe_hint() const {
  if (m_format == NetworkFormat::torchscript) {
    return "likely causes: group channels not in escnn's element order (element j turns by j "
           "steps counter-clockwise as displayed; for D_N the N rotations first, then r^k f, "
           "mirror first) or not field-major, channels in the wrong order (the pre-processing "
           "file's \"channels\" says " +
           std::string(m_pre.channels == OnnxChannels::grey  ? "grey"
                       : m_pre.channels == OnnxChannels::rgb ? "rgb"
                                                             : "bgr") +
           "), a layer that is not equivariant (an odd-sized stride, a non-square resize "
           "inside), or batch statistics computed in forward (batch_norm with training=True)";
  }
  return "likely causes: a mean over H and W that OpenCV's ONNX importer miscomputes (dynamic H "
         "and W, or another size than exported at: export GlobalAveragePool or at the orbit's "
         "size), a non-square input, group channels not in escnn's element order or not "
         "field-major, or a network that is not equivariant";
}

void OnnxScorer::probe_group(const Orbit& orbit) {
  const Group& group = orbit.group();
  const cv::Mat& canvas = orbit.canvas_image();
  // The probe is square, at the network's input size (or, fed at the canvas size, at the
  // canvas's larger side), whatever the canvas: quarter turns map only a square onto itself.
  const int side = m_pre.input_size ? m_pre.input_size->width : std::max(canvas.cols, canvas.rows);
  const std::string canvas_size = std::to_string(canvas.cols) + "x" + std::to_string(canvas.rows);
  const std::string where =
      "the probe image at " + std::to_string(side) + "x" + std::to_string(side) +
      (m_pre.input_size ? " (the network's input size; the frames' canvas is " + canvas_size + ")"
       : canvas.cols == canvas.rows
           ? std::string(" (the frames' canvas size)")
           : " (the larger side of the frames' " + canvas_size + " canvas)");
  // Resizing a square to a non-square input_size does not commute with quarter turns: such a
  // network is refused whatever it gives (a network that needs square inputs may fail on it).
  const bool square_input =
      !m_pre.input_size || m_pre.input_size->width == m_pre.input_size->height;
  const cv::Mat base = probe_image({side, side}, canvas.type());
  std::vector<double> a;
  bool runs = true;
  try {
    a = activations(base, group);
  } catch (const Error&) {
    if (square_input) {
      throw;
    }
    runs = false;
    a.assign(static_cast<std::size_t>(group.order()), NAN);
  }
  const double scale = magnitude(a);
  const double spread = spread_of(a);
  const int n = group.order();
  double worst = 0, worst_reversed = 0;
  int worst_element = 0;
  for (int h = 1; h < n; ++h) {
    if (!group.quarter_turn(h)) {
      continue;
    }
    const std::vector<double> b = runs ? activations(turn_exactly(base, group, h), group) : a;
    // An equivariant network's activations move as the regular representation does:
    // a_j(h . P) = a_{h^-1 j}(P). `reversed`: as if element j turned the other way round.
    const double deviation = deviation_as(b, a, group, h);
    if (deviation > worst) {
      worst = deviation;
      worst_element = h;
    }
    worst_reversed = std::max(worst_reversed, deviation_as(b, a, group, group.inverse(h)));
  }
  // Float round-off, a few ulps, is allowed on top of the share of the spread.
  const double limit = std::max(kProbeTolerance * spread, 64 * kFloatEpsilon * scale);
  const bool finite = std::isfinite(scale) && std::isfinite(worst);
  if (square_input && finite && worst <= limit) {
    probe_interpolated(orbit, side);
    return;
  }
  std::string hint;
  if (!square_input) {
    hint = "its input_size [" + std::to_string(m_pre.input_size->width) + ", " +
           std::to_string(m_pre.input_size->height) +
           "] is not square, and resizing a square to it does not commute with quarter turns: "
           "use a square input_size or none";
  } else if (finite && worst_reversed <= limit) {
    hint =
        "its activations move the other way round: its element j rotates by -j steps, not "
        "counter-clockwise as displayed (eq(7), \"Exporting a network\"); reverse the order "
        "of its group channels";
  } else {
    hint = probe_hint();
  }
  const std::string measured =
      finite ? "its activations of the probe turned by element " + std::to_string(worst_element) +
                   " of " + group.name() + " differ from the probe's permuted ones by " +
                   number_text(worst) + " (" + number_text(spread > 0 ? worst / spread : worst) +
                   " of their spread " + number_text(spread) + "; limit " +
                   number_text(kProbeTolerance) + ")"
      : runs ? "it gave activations that are not finite numbers"
             : "it fails on its input size";
  throw Error(model_text() + " is not equivariant on " + where + ": " + measured + "; " + hint +
              "; --no-probe skips this check");
}

void OnnxScorer::probe_interpolated(const Orbit& orbit, int side) {
  const Group& group = orbit.group();
  const int n = group.rotations();
  if (group.quarter_turn(1)) {
    return;  // every element permutes the grid: probed exactly above
  }
  // The generator r, and the element nearest 45 degrees, turned by the orbit's own
  // interpolation, on the directional probe cut to its inscribed disk (nothing comes into or
  // leaves view).
  std::vector<int> elements = {1};
  const int diagonal = std::max(1, static_cast<int>(std::lround(n / 8.0)));
  if (diagonal != 1 && !group.quarter_turn(diagonal)) {
    elements.push_back(diagonal);
  }
  OrbitSpec spec = orbit.spec();
  spec.canvas = CanvasPolicy::keep;
  spec.translation = Translation::none;
  spec.disk_mask = true;
  cv::Mat base = directional_probe_image({side, side}, orbit.canvas_image().type());
  apply_disk_mask(base, spec.fill);
  const Orbit probe(base, spec);
  const std::vector<double> a = activations(base, group);
  const double spread = spread_of(a);
  const double floor = 64 * kFloatEpsilon * magnitude(a);
  for (const int h : elements) {
    const cv::Mat& turned = probe.element(h);
    const std::vector<double> b = activations(turned, group);
    // The relabeling of the |G| that fits best: the element the network saw.
    int best = 0;
    std::vector<double> as(static_cast<std::size_t>(group.order()));
    for (int k = 0; k < group.order(); ++k) {
      as[static_cast<std::size_t>(k)] = deviation_as(b, a, group, k);
      if (as[static_cast<std::size_t>(k)] < as[static_cast<std::size_t>(best)]) {
        best = k;
      }
    }
    const double expected = as[static_cast<std::size_t>(h)];
    const int steps = std::abs(group.element(best).rotation - h);
    const bool near = !group.element(best).mirror && std::min(steps, n - steps) <= 1;
    if (std::isfinite(expected) && (near || expected <= floor)) {
      continue;
    }
    // The resampling's own effect, for the message: the probe turned there and back.
    const Orbit back(turned, spec);
    const std::vector<double> c = activations(back.element(group.inverse(h)), group);
    double resampling = 0;
    for (std::size_t j = 0; j < a.size(); ++j) {
      resampling = std::max(resampling, gap(c[j], a[j]));
    }
    const double step = 360.0 / n;
    const std::string element =
        "element " + std::to_string(h) + " (" + number_text(h * step) + " deg)";
    std::string hint;
    if (std::isfinite(expected)) {
      hint = "its activations of the probe turned by " + element + " move as element " +
             std::to_string(best) + "'s would (deviation " +
             number_text(as[static_cast<std::size_t>(best)]) + ", against " +
             number_text(expected) + " as element " + std::to_string(h) +
             "'s; more than one step of " + number_text(step) + " deg apart)";
      const int u = group.element(best).rotation;
      if (best == group.inverse(h)) {
        hint +=
            ": its element j rotates by -j steps, not counter-clockwise as displayed; reverse "
            "the order of its group channels";
      } else if (h == 1 && !group.element(best).mirror && std::gcd(u, n) == 1) {
        hint +=
            ": its group channels are not in escnn's element order (element j turns by j "
            "steps of " +
            number_text(step) + " deg; channels numbered j -> " + std::to_string(u) + " j mod " +
            std::to_string(n) + " move so)";
      } else {
        hint +=
            ": its group channels are not in escnn's element order, or it does not turn "
            "its filters by that angle";
      }
    } else {
      hint = "its activations of the probe turned by " + element + " are not finite numbers";
    }
    hint += " (the resampling alone, turned there and back, moves them by " +
            number_text(resampling) + "; their spread is " + number_text(spread) + ")";
    throw Error(model_text() + " is not equivariant on the directional probe image at " +
                std::to_string(side) + "x" + std::to_string(side) + " (cut to its disk): " + hint +
                "; --no-probe skips this check");
  }
}

void OnnxScorer::probe_batch(const Orbit& orbit) {
  const int n = orbit.size();
  if (n < 2) {
    return;
  }
  // The probe at the canvas size: with the canvas kept and no centring, its orbit's images
  // have the size of the orbit's.
  OrbitSpec spec = orbit.spec();
  spec.canvas = CanvasPolicy::keep;
  spec.translation = Translation::none;
  const Orbit probe(probe_image(orbit.canvas_image().size(), orbit.canvas_image().type()), spec);
  std::vector<const cv::Mat*> images;
  for (int i = 0; i < probe.size(); ++i) {
    images.push_back(&probe.element(i));
  }
  const Tensor batched = forward(images);
  const std::int64_t per_image = batched.shape.empty() || batched.shape[0] != probe.size()
                                     ? 0
                                     : batched.elements() / probe.size();
  if (per_image == 0) {
    return;  // score() says what is wrong with the output's shape
  }
  double scale = 0, worst = 0;
  int worst_item = 0;
  for (int i = 0; i < probe.size(); ++i) {
    const Tensor one = forward({images[static_cast<std::size_t>(i)]});
    if (one.elements() != per_image) {
      throw Error(model_text() + " gave " + std::to_string(one.elements()) +
                  " numbers for one image but " + std::to_string(per_image) +
                  " per image of a batch of " + std::to_string(n) +
                  "; --no-probe skips this check");
    }
    for (std::int64_t k = 0; k < per_image; ++k) {
      const double x = batched.data[static_cast<std::size_t>(i * per_image + k)];
      const double y = one.data[static_cast<std::size_t>(k)];
      scale = std::max({scale, std::abs(x), std::abs(y)});
      if (gap(x, y) > worst) {
        worst = gap(x, y);
        worst_item = i;
      }
    }
  }
  if (!(worst <= kBatchProbeTolerance * scale)) {
    throw Error(model_text() + " gives another output for an image in a batch of " +
                std::to_string(n) + " than for the image alone: item " +
                std::to_string(worst_item) + " of the probe's orbit differs by " +
                number_text(worst) + " (" + number_text(scale > 0 ? worst / scale : worst) +
                " of the outputs' scale; limit " + number_text(kBatchProbeTolerance) +
                "); likely causes: batch norm in training mode (export after model.eval()), or a "
                "reshape that fixes the batch size (export with a dynamic batch axis); "
                "--no-probe skips this check");
  }
}

double OnnxScorer::tie_floor(const std::vector<double>& scores) const {
  return 4 * kFloatEpsilon * std::sqrt(std::max(1.0, m_reduced)) * magnitude(scores);
}

std::vector<double> OnnxScorer::score(const Orbit& orbit) {
  const Group& group = orbit.group();
  check_group(group);
  probe(orbit);
  const int n = orbit.size();
  std::vector<double> scores(static_cast<std::size_t>(n));
  if (m_pre.kind == OnnxKind::group) {
    const std::vector<double> a = activations(orbit.canvas_image(), group);
    for (int i = 0; i < n; ++i) {
      scores[static_cast<std::size_t>(i)] = a[static_cast<std::size_t>(group.inverse(i))];
    }
    check_scores(scores, n, model_text());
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
    throw Error(model_text() + " gave an output of shape " + shape_text(out.shape) +
                " for a batch of " + g + " images; expected " + expected);
  }
  m_reduced = m_item + double(per_image);
  for (int i = 0; i < n; ++i) {
    const float* item = out.data.data() + i * per_image;
    scores[static_cast<std::size_t>(i)] = reference ? cosine(item, m_pre.reference) : item[0];
  }
  check_scores(scores, n, model_text());
  return scores;
}

std::unique_ptr<Scorer> make_onnx_scorer(const std::string& text, const NetworkSettings& settings) {
  const OnnxSpec spec = parse_onnx_spec(text, "onnx");
  return std::make_unique<OnnxScorer>(NetworkFormat::onnx, spec.model, spec.preprocessing,
                                      settings);
}

std::unique_ptr<Scorer> make_torchscript_scorer(const std::string& text,
                                                const NetworkSettings& settings) {
  const OnnxSpec spec = parse_onnx_spec(text, "torchscript");
  return std::make_unique<OnnxScorer>(NetworkFormat::torchscript, spec.model, spec.preprocessing,
                                      settings);
}

}  // namespace eq
