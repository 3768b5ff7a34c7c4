// eq_torch.so: libtorch's TorchScript interpreter behind the C interface of torch_abi.hpp, loaded
// by the tools only when a scorer runs a TorchScript model.
#include <ATen/Parallel.h>
#include <torch/cuda.h>
#include <torch/script.h>

#include <malloc.h>

#include <cstdlib>
#include <exception>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "eq/plugin/plugin_message.hpp"
#include "eq/plugin/torch/train.hpp"
#include "eq/plugin/torch_abi.hpp"

namespace eq::plugin {

struct TorchNet {
  torch::jit::Module module;
  c10::Device device = c10::Device(c10::kCPU);
  int threads = 1;
  bool saved_in_training = false;  // the module's training flag as loaded
  at::Tensor output;               // the last forward pass's output, on the CPU, contiguous float
};

struct TorchTrained {
  torch_net::Trained trained;
};

namespace {

// libtorch's warnings (TORCH_WARN: deprecated operators, tracer notes) would reach stderr
// between the tool's own lines; a model that works is not the user's to debug here, and one
// that does not fails with an exception whose message the tool prints.
class SilentWarnings : public c10::WarningHandler {
 public:
  void process(const c10::SourceLocation&, const std::string&, const bool) override {}
};

// Once per process: libtorch's warnings and log lines off, and glibc's malloc told to keep
// activation-sized blocks. A forward pass allocates and frees tensors of several MB (a 224x224
// canvas through 64 channels is 12.8 MB a layer); by default glibc serves those with mmap and
// gives them back with munmap, so that every pass faults its activations in again: 1.7 times
// torch's time per frame at 224x224 in bench/run.sh. reference.py makes the same three calls
// for torch in Python (keep_heap).
void setup_process() {
  static std::once_flag once;
  std::call_once(once, [] {
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 256 << 20);
    mallopt(M_TOP_PAD, 64 << 20);
    static SilentWarnings silent;
    c10::Warning::set_warning_handler(&silent);
    FLAGS_caffe2_log_level = 3;  // c10's own LOG(...) lines: fatal ones only
  });
}

// An error raised inside a TorchScript module's code comes as "The following operation failed
// in the TorchScript interpreter." and two tracebacks (the serialized code's, then the original
// source's), with the cause on the last line ("RuntimeError: Given groups=1, ..."): the cause,
// and where in the serialized code it was raised. Other text is returned as it is.
std::string interpreter_cause(const std::string& text) {
  if (text.find("The following operation failed in the TorchScript interpreter") ==
      std::string::npos) {
    return text;
  }
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    lines.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  std::string cause, where;
  for (auto line = lines.rbegin(); line != lines.rend(); ++line) {
    if (line->find_first_not_of(" \t") != std::string::npos) {
      cause = *line;
      break;
    }
  }
  const std::size_t colon = cause.find(": ");
  if (colon != std::string::npos && colon > 0 && cause.compare(0, 1, " ") != 0 &&
      cause.substr(0, colon).find(' ') == std::string::npos &&
      cause.substr(0, colon).find("Error") != std::string::npos) {
    cause = cause.substr(colon + 2);  // "RuntimeError: ..." -> "..."
  }
  // The serialized code's last frame: "  File "code/__torch__.py", line 29, in _conv_forward".
  for (const std::string& line : lines) {
    if (line.find("Traceback of TorchScript, original code") != std::string::npos)
      break;
    const std::size_t file = line.find("File \"");
    if (file != std::string::npos)
      where = line.substr(file + 5);
  }
  return "the module's code failed: " + cause + (where.empty() ? "" : " (at " + where + ")");
}

// Fills `message` from the exception in flight (call in a catch block). c10::Error::what()
// appends a C++ stack trace ("Exception raised from ..."): what_without_backtrace() is the
// message proper.
void describe_failure(DnnMessage* message) {
  try {
    throw;
  } catch (const c10::Error& e) {
    ::eq::plugin::set_message(message, interpreter_cause(e.what_without_backtrace()),
                              "\nException raised from");
  } catch (const std::exception& e) {
    ::eq::plugin::set_message(message, interpreter_cause(e.what()), "\nException raised from");
  } catch (...) {
    ::eq::plugin::set_message(message, "unknown failure");
  }
}

// `threads` intra-op threads for the calling thread's next parallel regions (OpenMP's count is
// per thread: a worker thread starts with the process default).
void use_threads(int threads) {
  if (at::get_num_threads() != threads) {
    at::set_num_threads(threads);
  }
}

// The tensor of `value` that `name` selects (see eq_torch_forward), or throws std::runtime_error.
at::Tensor select_output(const c10::IValue& value, const std::string& name) {
  if (value.isTensor()) {
    if (!name.empty()) {
      throw std::runtime_error(
          "the model returned one tensor, not a tuple or dict with an "
          "output named '" +
          name + "'");
    }
    return value.toTensor();
  }
  if (value.isTuple() || value.isList()) {
    const std::vector<c10::IValue> items =
        value.isTuple() ? value.toTupleRef().elements().vec() : value.toListRef().vec();
    if (items.empty()) {
      throw std::runtime_error("the model returned an empty tuple");
    }
    std::size_t index = items.size() - 1;
    if (!name.empty()) {
      char* end = nullptr;
      const unsigned long n = std::strtoul(name.c_str(), &end, 10);
      if (*end != '\0' || n >= items.size()) {
        throw std::runtime_error("the model returned " + std::to_string(items.size()) +
                                 " outputs; output '" + name + "' is not an index below that");
      }
      index = n;
    }
    return select_output(items[index], "");
  }
  if (value.isGenericDict()) {
    const auto dict = value.toGenericDict();
    std::string keys;
    for (const auto& entry : dict) {
      const std::string key =
          entry.key().isString() ? entry.key().toStringRef() : entry.key().tagKind();
      if (entry.key().isString() && key == name) {
        return select_output(entry.value(), "");
      }
      keys += (keys.empty() ? "'" : ", '") + key + "'";
    }
    if (name.empty()) {
      throw std::runtime_error("the model returned a dict (keys " + keys +
                               "); name the one to read with \"output\" in the "
                               "pre-processing file");
    }
    throw std::runtime_error("the model returned a dict without the output '" + name +
                             "' (its keys: " + keys + ")");
  }
  throw std::runtime_error("the model returned a " + value.tagKind() + ", not a tensor");
}

}  // namespace

extern "C" {

__attribute__((visibility("default"))) int eq_torch_abi_version() {
  return kTorchAbiVersion;
}

__attribute__((visibility("default"))) TorchNet* eq_torch_load(const char* path, const char* device,
                                                               int threads, DnnMessage* message) {
  *message = DnnMessage{};
  setup_process();
  try {
    if (threads < 1) {
      set_message(message, "intra-op threads " + std::to_string(threads) + " (must be >= 1)");
      return nullptr;
    }
    const std::string device_name = device != nullptr && *device != '\0' ? device : "cpu";
    c10::Device where(c10::kCPU);
    try {
      where = c10::Device(device_name);
    } catch (const c10::Error&) {
      set_message(message, "unknown device '" + device_name + "' (use cpu, cuda or cuda:N)");
      return nullptr;
    }
    if (where.is_cuda() && !torch::cuda::is_available()) {
      set_message(message, "device '" + device_name + "': " +
                               (at::hasCUDA() ? std::string("no CUDA device is available")
                                              : std::string("this libtorch was built without "
                                                            "CUDA; use --device cpu")));
      return nullptr;
    }
    if (!where.is_cpu() && !where.is_cuda()) {
      set_message(message, "device '" + device_name + "' is not supported (use cpu or cuda)");
      return nullptr;
    }
    use_threads(threads);
    auto net = std::make_unique<TorchNet>();
    net->device = where;
    net->threads = threads;
    net->module = torch::jit::load(path, where);
    // nn.Module's flag; a frozen module has none (torch.jit.freeze needs eval mode, and
    // is_training() would take the missing flag for training).
    net->saved_in_training =
        net->module.hasattr("training") && net->module.attr("training").toBool();
    net->module.eval();
    // Freezing inlines the parameters and folds batch norms into the convolutions, as
    // torch.jit.freeze does; a module that cannot be frozen (no forward, already frozen) runs
    // as it is.
    try {
      net->module = torch::jit::freeze(net->module);
    } catch (const std::exception&) {
    }
    return net.release();
  } catch (...) {
    describe_failure(message);
  }
  return nullptr;
}

__attribute__((visibility("default"))) int eq_torch_forward(TorchNet* net, const float* input,
                                                            const std::int64_t* shape, int dims,
                                                            const char* output_name,
                                                            DnnOutput* output,
                                                            DnnMessage* message) {
  *message = DnnMessage{};
  *output = DnnOutput{};
  try {
    if (dims < 1 || dims > kDnnMaxDims) {
      ::eq::plugin::set_message(message, "an input of " + std::to_string(dims) + " dimensions");
      return 1;
    }
    for (int i = 0; i < dims; ++i) {
      if (shape[i] < 1 || shape[i] > (1 << 30)) {
        ::eq::plugin::set_message(message, "an input dimension of " + std::to_string(shape[i]));
        return 1;
      }
    }
    use_threads(net->threads);
    c10::InferenceMode inference;
    // from_blob borrows the caller's floats for the duration of the call (no copy on the CPU).
    at::Tensor in = torch::from_blob(const_cast<float*>(input), at::IntArrayRef(shape, dims),
                                     torch::TensorOptions().dtype(torch::kFloat32));
    if (!net->device.is_cpu()) {
      in = in.to(net->device);
    }
    const c10::IValue value = net->module.forward({in});
    at::Tensor result = select_output(value, output_name != nullptr ? output_name : "");
    result = result.to(torch::kCPU, torch::kFloat32).contiguous();
    if (result.dim() > kDnnMaxDims || result.dim() < 1) {
      ::eq::plugin::set_message(message,
                                "an output of " + std::to_string(result.dim()) + " dimensions");
      return 1;
    }
    net->output = result;
    output->dims = static_cast<int>(result.dim());
    for (int i = 0; i < output->dims; ++i) {
      output->shape[i] = result.size(i);
    }
    output->data = net->output.data_ptr<float>();
    return 0;
  } catch (...) {
    describe_failure(message);
  }
  return 1;
}

__attribute__((visibility("default"))) void eq_torch_free(TorchNet* net) {
  delete net;
}

__attribute__((visibility("default"))) int eq_torch_saved_in_training_mode(const TorchNet* net) {
  return net != nullptr && net->saved_in_training ? 1 : 0;
}

__attribute__((visibility("default"))) TorchTrained* eq_torch_train(
    const TorchTrainSpec* spec, const TorchTrainData* data, TorchProgressFn progress, void* context,
    TorchTrainResult* result, DnnMessage* message) {
  *message = DnnMessage{};
  *result = TorchTrainResult{};
  setup_process();
  try {
    auto trained = std::make_unique<TorchTrained>();
    trained->trained = torch_net::train(*spec, *data, progress, context);
    const torch_net::Trained& t = trained->trained;
    result->status = t.status;
    result->epochs_done = t.epochs_done;
    result->loss = t.loss;
    result->parameters = t.parameters;
    if (t.status != kTorchTrainDone) {
      if (t.status == kTorchTrainFailed) {
        ::eq::plugin::set_message(message, t.message);
      }
      return nullptr;
    }
    result->train_identity_rate = t.train_identity_rate;
    result->held_out_identity_rate = t.held_out_identity_rate;
    result->model = t.bytes.data();
    result->model_size = static_cast<std::int64_t>(t.bytes.size());
    result->reference = t.reference.empty() ? nullptr : t.reference.data();
    return trained.release();
  } catch (...) {
    result->status = kTorchTrainFailed;
    describe_failure(message);
  }
  return nullptr;
}

__attribute__((visibility("default"))) void eq_torch_trained_free(TorchTrained* trained) {
  delete trained;
}

}  // extern "C"

}  // namespace eq::plugin
