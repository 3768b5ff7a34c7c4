#include "eq/score/network_fit.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>

#include "eq/diagnostics.hpp"
#include "eq/error.hpp"
#include "eq/io/atomic_file.hpp"
#include "eq/score/fit.hpp"
#include "eq/score/onnx_preprocessing.hpp"
#include "eq/score/torch_plugin.hpp"

namespace eq {
namespace {

using json = nlohmann::json;

// The images, pre-processed as the scorer does with mean 0 and standard deviation 1 (the
// standardization is applied once the training images' statistics are known).
struct TrainingImages {
  OnnxPreprocessing pre;
  std::vector<float> inputs;
  std::vector<unsigned char> held_out;
  cv::Size first_canvas;
  std::string first_label;
  int per_image = 1;
  std::vector<double> sum, sum_squares;  // per channel, over the training part
  double values = 0;                     // per channel, over the training part

  long images() const { return static_cast<long>(held_out.size()); }
  std::size_t item_floats() const {
    return static_cast<std::size_t>(pre.input_channels()) *
           static_cast<std::size_t>(pre.input_size->area());
  }
};

std::string percent(double rate) {
  if (std::isnan(rate))
    return "-";
  char text[32];
  std::snprintf(text, sizeof text, "%.1f %%", 100 * rate);
  return text;
}

std::string clock_text(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  char text[32];
  if (s >= 3600)
    std::snprintf(text, sizeof text, "%ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
  else
    std::snprintf(text, sizeof text, "%ld:%02ld", s / 60, s % 60);
  return text;
}

// The progress line on standard error, when it is a terminal: redrawn in place at most four
// times a second and at every epoch's end, ended with a newline by finish().
class ProgressLine {
 public:
  explicit ProgressLine(bool enabled) : m_enabled(enabled && ::isatty(STDERR_FILENO) == 1) {}
  ~ProgressLine() { finish(); }

  void draw(const plugin::TorchTrainProgress& p) {
    if (!m_enabled)
      return;
    const auto now = std::chrono::steady_clock::now();
    if (!p.epoch_ended && m_drawn && now - m_last < std::chrono::milliseconds(250))
      return;
    m_last = now;
    const double left =
        p.steps_done > 0 ? p.seconds / double(p.steps_done) * double(p.steps_total - p.steps_done)
                         : 0.0;
    const std::string line =
        program_name() + ": epoch " + std::to_string(std::min(p.epoch + 1, p.epochs)) + "/" +
        std::to_string(p.epochs) + " (step " + std::to_string(p.steps_done) + "/" +
        std::to_string(p.steps_total) + "), loss " +
        (std::isnan(p.loss) ? std::string("-") : std::to_string(p.loss).substr(0, 6)) +
        ", held-out identity " + percent(p.held_out_identity_rate) + ", " + clock_text(left) +
        " left";
    std::fprintf(stderr, "\r%s\033[K", line.c_str());
    std::fflush(stderr);
    m_drawn = true;
  }

  void finish() {
    if (m_enabled && m_drawn) {
      std::fputc('\n', stderr);
      std::fflush(stderr);
    }
    m_drawn = false;
  }

 private:
  bool m_enabled;
  bool m_drawn = false;
  std::chrono::steady_clock::time_point m_last;
};

// SIGINT and SIGTERM set a flag while the training runs (the training stops at its next step,
// and nothing is written); the previous handlers come back afterwards.
volatile std::sig_atomic_t g_interrupted = 0;

void on_interrupt(int signal) {
  g_interrupted = signal;
}

class InterruptGuard {
 public:
  InterruptGuard() {
    g_interrupted = 0;
    struct sigaction action {};
    action.sa_handler = on_interrupt;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, &m_int);
    sigaction(SIGTERM, &action, &m_term);
  }
  ~InterruptGuard() {
    sigaction(SIGINT, &m_int, nullptr);
    sigaction(SIGTERM, &m_term, nullptr);
  }
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

  static int signal() { return g_interrupted; }

 private:
  struct sigaction m_int {};
  struct sigaction m_term {};
};

json preprocessing_json(const TrainingImages& set, const OrbitSpec& spec, NetworkKind kind,
                        const float* reference, int features) {
  json pre = {{"kind", kind == NetworkKind::gcnn ? "group" : "reference"},
              {"group", spec.group.name()},
              {"input_size", {set.pre.input_size->width, set.pre.input_size->height}},
              {"resize", "area"},
              {"channels", set.pre.channels == OnnxChannels::grey  ? "grey"
                           : set.pre.channels == OnnxChannels::rgb ? "rgb"
                                                                   : "bgr"},
              {"mean", set.pre.mean},
              {"std", set.pre.std}};
  if (kind == NetworkKind::gcnn) {
    pre["fields"] = 1;
    pre["pool"] = "mean";
  } else {
    pre["reference"] = std::vector<double>(reference, reference + features);
  }
  return pre;
}

// Writes the model and its pre-processing file, each whole or not at all.
void write_files(const std::string& model_path, const char* model, std::int64_t size,
                 const std::string& preprocessing_path, const json& pre) {
  io::AtomicFile model_file(model_path);
  model_file.write(std::string_view(model, static_cast<std::size_t>(size)));
  io::AtomicFile pre_file(preprocessing_path);
  pre_file.write(pre.dump(1) + "\n");
  model_file.commit();
  pre_file.commit();
}

TrainingImages read_images(const FitInputs& inputs, const io::Limits& limits, const OrbitSpec& spec,
                           const NetworkFitOptions& options) {
  TrainingImages set;
  set.per_image = options.kind == NetworkKind::refcnn ? spec.group.order() : 1;
  bool said_sizes = false;
  for_each_training_image(inputs, limits, [&](const cv::Mat& image, const std::string& label) {
    try {
      const Orbit orbit(image, spec);
      const cv::Size canvas = orbit.canvas_image().size();
      if (set.held_out.empty()) {
        set.first_canvas = canvas;
        set.first_label = label;
        const int side = options.input_size > 0 ? options.input_size
                                                : std::min(NetworkFitOptions::kDefaultInputSize,
                                                           std::max(canvas.width, canvas.height));
        set.pre.kind = options.kind == NetworkKind::gcnn ? OnnxKind::group : OnnxKind::reference;
        set.pre.group = spec.group;
        set.pre.input_size = cv::Size(side, side);
        set.pre.resize = cv::INTER_AREA;
        const std::string channels = !options.channels.empty() ? options.channels
                                     : image.channels() <= 2   ? "grey"
                                                               : "rgb";
        set.pre.channels = channels == "rgb"   ? OnnxChannels::rgb
                           : channels == "bgr" ? OnnxChannels::bgr
                                               : OnnxChannels::grey;
        set.pre.mean.assign(static_cast<std::size_t>(set.pre.input_channels()), 0.0);
        set.pre.std.assign(static_cast<std::size_t>(set.pre.input_channels()), 1.0);
        set.sum.assign(set.pre.mean.size(), 0.0);
        set.sum_squares.assign(set.pre.mean.size(), 0.0);
      } else if (canvas != set.first_canvas && !said_sizes) {
        warn(label + " has a canvas of " + std::to_string(canvas.width) + "x" +
             std::to_string(canvas.height) + ", " + set.first_label + " one of " +
             std::to_string(set.first_canvas.width) + "x" +
             std::to_string(set.first_canvas.height) +
             ": every canvas is resized to the network's input size " +
             std::to_string(set.pre.input_size->width) + "x" +
             std::to_string(set.pre.input_size->height) + " (said once)");
        said_sizes = true;
      }
      const std::size_t item = set.item_floats();
      const std::uint64_t bytes =
          (std::uint64_t(set.images()) + 1) * std::uint64_t(set.per_image) * item * 4;
      if (bytes > kMaxTrainingBytes) {
        throw Error(
            "the training images take more than " + std::to_string(kMaxTrainingBytes >> 30) +
            " GiB at the input size " + std::to_string(set.pre.input_size->width) + " (image " +
            std::to_string(set.images() + 1) + "): use a smaller --input-size or fewer images");
      }
      const bool held = is_held_out(options.seed, set.images(), options.held_out);
      const std::size_t plane = static_cast<std::size_t>(set.pre.input_size->area());
      for (int e = 0; e < set.per_image; ++e) {
        const std::size_t at = set.inputs.size();
        set.inputs.resize(at + item);
        onnx_preprocess(orbit.element(e), set.pre, set.inputs.data() + at);
        if (held)
          continue;
        for (std::size_t c = 0; c < set.sum.size(); ++c) {
          const float* v = set.inputs.data() + at + c * plane;
          for (std::size_t p = 0; p < plane; ++p) {
            set.sum[c] += v[p];
            set.sum_squares[c] += double(v[p]) * double(v[p]);
          }
        }
        if (e == 0)
          set.values += double(plane);
      }
      set.held_out.push_back(held ? 1 : 0);
    } catch (const UsageError&) {
      throw;
    } catch (const Error& e) {
      throw Error(label + ": " + e.what());
    }
  });
  return set;
}

// Standardizes the inputs by the training part's statistics, exactly as onnx_preprocess does
// with them (the same OpenCV call on the same floats).
void standardize(TrainingImages& set) {
  const std::size_t channels = set.sum.size();
  // Over the training items (the orbit's elements for refcnn, all of them counted).
  const double n = set.values * double(set.per_image);
  for (std::size_t c = 0; c < channels; ++c) {
    const double mean = n > 0 ? set.sum[c] / n : 0.0;
    const double variance = n > 0 ? std::max(0.0, set.sum_squares[c] / n - mean * mean) : 0.0;
    const double sd = std::sqrt(variance);
    set.pre.mean[c] = mean;
    set.pre.std[c] = sd > 1e-6 ? sd : 1.0;
  }
  const cv::Size size = *set.pre.input_size;
  const std::size_t plane = static_cast<std::size_t>(size.area());
  for (std::size_t at = 0; at < set.inputs.size(); at += plane * channels) {
    for (std::size_t c = 0; c < channels; ++c) {
      cv::Mat values(size, CV_32F, set.inputs.data() + at + c * plane);
      values.convertTo(values, CV_32F, 1.0 / set.pre.std[c], -set.pre.mean[c] / set.pre.std[c]);
    }
  }
}

struct Callback {
  ProgressLine* line;
  const NetworkFitOptions* options;
  const TrainingImages* set;
  const OrbitSpec* spec;
  std::string model_path, preprocessing_path;
  int features = 0;
  int checkpoint_epoch = 0;
  std::string failure;  // a checkpoint that could not be written
};

int on_progress(void* context, const plugin::TorchTrainProgress* p) {
  auto& c = *static_cast<Callback*>(context);
  c.line->draw(*p);
  if (p->epoch_ended && p->model != nullptr) {
    try {
      write_files(c.model_path, p->model, p->model_size, c.preprocessing_path,
                  preprocessing_json(*c.set, *c.spec, c.options->kind, p->reference, c.features));
      c.checkpoint_epoch = p->epoch;
    } catch (const Error& e) {
      c.failure = e.what();
      return 1;
    }
  }
  return InterruptGuard::signal() != 0 ? 1 : 0;
}

std::string signal_name(int signal) {
  return signal == SIGINT ? "SIGINT" : signal == SIGTERM ? "SIGTERM" : std::to_string(signal);
}

}  // namespace

NetworkKind parse_network_kind(const std::string& name) {
  if (name == "gcnn")
    return NetworkKind::gcnn;
  if (name == "refcnn")
    return NetworkKind::refcnn;
  throw UsageError("--network must be gcnn or refcnn, not " + quote(name) +
                   did_you_mean(name, {"gcnn", "refcnn"}));
}

std::string to_string(NetworkKind kind) {
  return kind == NetworkKind::gcnn ? "gcnn" : "refcnn";
}

std::string default_preprocessing_path(const std::string& model_path) {
  return std::filesystem::path(model_path).replace_extension(".json").string();
}

int NetworkFitOptions::width_for(int order) const {
  if (width > 0)
    return width;
  if (kind == NetworkKind::refcnn)
    return 16;
  return std::max(2, (32 + order - 1) / order);
}

void NetworkFitOptions::validate() const {
  auto range = [](const std::string& option, long long value, long long low, long long high) {
    if (value < low || value > high) {
      throw UsageError(option + " must be from " + std::to_string(low) + " to " +
                       std::to_string(high) + ", not " + std::to_string(value));
    }
  };
  if (input_size != 0)
    range("--input-size", input_size, 1, 1024);
  if (!channels.empty() && channels != "grey" && channels != "gray" && channels != "rgb" &&
      channels != "bgr") {
    throw UsageError("--channels must be grey, rgb or bgr, not " + quote(channels) +
                     did_you_mean(channels, {"grey", "rgb", "bgr"}));
  }
  range("--layers", layers, 1, 8);
  range("--kernel", kernel, 1, 15);
  if (kernel % 2 == 0)
    throw UsageError("--kernel must be odd, not " + std::to_string(kernel));
  if (width != 0)
    range("--width", width, 1, 512);
  range("--features", features, 2, 4096);
  range("--epochs", epochs, 0, 100000);
  range("--batch", batch, 1, 65536);
  if (!(learning_rate > 0) || !std::isfinite(learning_rate)) {
    throw UsageError("--learning-rate must be a finite number > 0, not " +
                     std::to_string(learning_rate));
  }
  if (!(weight_decay >= 0) || !std::isfinite(weight_decay)) {
    throw UsageError("--weight-decay must be a finite number >= 0, not " +
                     std::to_string(weight_decay));
  }
  if (!(held_out >= 0 && held_out < 1))
    throw UsageError("the held-out fraction must be in [0, 1), not " + std::to_string(held_out));
  range("--intra-threads", threads, 1, 1024);
}

json fit_network(const FitInputs& inputs, const io::Limits& limits, const OrbitSpec& spec,
                 const NetworkFitOptions& options, const std::string& model_path,
                 const std::string& preprocessing_path) {
  options.validate();
  if (std::filesystem::path(model_path).extension() == ".json" ||
      preprocessing_path == model_path) {
    throw UsageError("--model " + model_path +
                     ": a network's model is a TorchScript file (MODEL.pt), and its "
                     "pre-processing file goes beside it, as " +
                     quote(default_preprocessing_path(model_path)));
  }
  const TorchPlugin& plugin = torch_plugin();
  if (!plugin.loaded())
    throw Error("cannot train a network: " + plugin.problem);

  TrainingImages set = read_images(inputs, limits, spec, options);
  const long held = std::count(set.held_out.begin(), set.held_out.end(), 1);
  const long train = set.images() - held;
  const int order = spec.group.order();
  if (train < order) {
    throw Error(std::to_string(train) + " training image" + (train == 1 ? "" : "s") + " (" +
                std::to_string(set.images()) + " read, " + std::to_string(held) + " held out) " +
                (train == 1 ? "is" : "are") + " too few to train a network for " +
                spec.group.name() + ": it needs at least " + std::to_string(order) +
                ", one per element of the group");
  }
  standardize(set);

  plugin::TorchTrainSpec s;
  s.kind = options.kind == NetworkKind::gcnn ? plugin::kTorchGroupNetwork
                                             : plugin::kTorchReferenceNetwork;
  s.rotations = spec.group.rotations();
  s.dihedral = spec.group.dihedral() ? 1 : 0;
  s.channels = set.pre.input_channels();
  s.height = set.pre.input_size->height;
  s.width = set.pre.input_size->width;
  s.layers = options.layers;
  s.kernel = options.kernel;
  s.width_per_layer = options.width_for(order);
  s.features = options.features;
  s.pool_max = options.pool_max ? 1 : 0;
  s.pooled = 1;
  s.epochs = options.epochs;
  s.batch = options.batch;
  s.learning_rate = options.learning_rate;
  s.weight_decay = options.weight_decay;
  s.logit_scale = options.logit_scale;
  s.seed = options.seed;
  s.threads = options.threads;
  s.checkpoints = options.checkpoints ? 1 : 0;

  plugin::TorchTrainData data;
  data.inputs = set.inputs.data();
  data.images = set.images();
  data.per_image = set.per_image;
  data.held_out = set.held_out.data();

  ProgressLine line(options.progress);
  Callback callback{&line,      &options, &set, &spec, model_path, preprocessing_path,
                    s.features, 0,        ""};
  plugin::TorchTrainResult result;
  plugin::DnnMessage message;
  const auto start = std::chrono::steady_clock::now();
  plugin::TorchTrained* trained = nullptr;
  int interrupted = 0;
  {
    const InterruptGuard guard;
    trained = plugin.train(&s, &data, on_progress, &callback, &result, &message);
    interrupted = InterruptGuard::signal();
  }
  line.finish();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const std::unique_ptr<plugin::TorchTrained, plugin::TorchTrainedFreeFn> owner(
      trained, plugin.trained_free);
  const std::string kept = callback.checkpoint_epoch > 0
                               ? "; " + quote(model_path) + " holds the checkpoint of epoch " +
                                     std::to_string(callback.checkpoint_epoch)
                               : "; no model written";
  if (result.status == plugin::kTorchTrainStopped) {
    if (!callback.failure.empty())
      throw Error(callback.failure + kept);
    throw Error("interrupted (" + signal_name(interrupted) + ") in epoch " +
                std::to_string(result.epochs_done + 1) + " of " + std::to_string(s.epochs) + kept);
  }
  if (result.status != plugin::kTorchTrainDone || trained == nullptr) {
    const std::string text = message.text;
    throw Error(text + kept +
                (text.find("not a finite number") != std::string::npos
                     ? " (a lower --learning-rate may help)"
                     : ""));
  }
  const json pre = preprocessing_json(set, spec, options.kind, result.reference, s.features);
  write_files(model_path, result.model, result.model_size, preprocessing_path, pre);

  auto rate = [](double r) { return std::isnan(r) ? json(nullptr) : json(r); };
  return {{"network", to_string(options.kind)},
          {"model", model_path},
          {"preprocessing", preprocessing_path},
          {"group", spec.group.name()},
          {"canvas", to_string(spec.canvas)},
          {"images", set.images()},
          {"train_images", train},
          {"held_out_images", held},
          {"held_out_fraction", options.held_out},
          {"seed", options.seed},
          {"input_size", s.width},
          {"channels", pre["channels"]},
          {"layers", s.layers},
          {"kernel", s.kernel},
          {"width", s.width_per_layer},
          {"pool", options.pool_max ? "max" : "mean"},
          {"epochs", result.epochs_done},
          {"batch", s.batch},
          {"learning_rate", s.learning_rate},
          {"weight_decay", s.weight_decay},
          {"intra_threads", s.threads},
          {"parameters", result.parameters},
          {"model_bytes", result.model_size},
          {"loss", rate(result.loss)},
          {"train_identity_rate", rate(result.train_identity_rate)},
          {"held_out_identity_rate", rate(result.held_out_identity_rate)},
          {"seconds", std::round(seconds * 10) / 10}};
}

}  // namespace eq
