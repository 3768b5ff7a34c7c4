// eq_dnn.so: OpenCV's dnn module behind the C interface of dnn_abi.hpp, loaded by the tools only
// when a scorer runs an ONNX network.
#include <cstdio>
#include <exception>
#include <mutex>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/dnn.hpp>
#include <string>
#include <vector>

#include "eq/plugin/dnn_abi.hpp"
#include "eq/plugin/plugin_message.hpp"

namespace eq::plugin {

struct DnnNet {
  cv::dnn::Net net;
  cv::Mat output;  // the last forward pass's output, kept for DnnOutput::data
};

namespace {

void set_message(DnnMessage* message, const cv::Exception& e) {
  ::eq::plugin::set_message(message, e.err.empty() ? std::string(e.what()) : e.err);
}

}  // namespace

extern "C" {

__attribute__((visibility("default"))) int eq_dnn_abi_version() {
  return kDnnAbiVersion;
}

__attribute__((visibility("default"))) DnnNet* eq_dnn_load(const char* path, DnnMessage* message) {
  *message = DnnMessage{};
  // OpenCV logs its importer's failures on stderr ("[ERROR:0@0.01] ...", 3 to 6 lines) before
  // throwing the exception that says the same: the tool's one line is made of the exception.
  static std::once_flag quiet;
  std::call_once(quiet,
                 [] { cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT); });
  try {
    auto* net = new DnnNet;
    try {
      net->net = cv::dnn::readNetFromONNX(path);
      if (net->net.empty()) {
        set_message(message, "OpenCV's dnn module read no layers from it");
        delete net;
        return nullptr;
      }
      net->net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
      net->net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
    } catch (...) {
      delete net;
      throw;
    }
    return net;
  } catch (const cv::Exception& e) {
    set_message(message, e);
  } catch (const std::exception& e) {
    set_message(message, e.what());
  } catch (...) {
    set_message(message, "unknown failure");
  }
  return nullptr;
}

__attribute__((visibility("default"))) int eq_dnn_forward(DnnNet* net, const float* input,
                                                          const std::int64_t* shape, int dims,
                                                          const char* output_name,
                                                          DnnOutput* output, DnnMessage* message) {
  *message = DnnMessage{};
  *output = DnnOutput{};
  try {
    if (dims < 1 || dims > kDnnMaxDims) {
      set_message(message, "an input of " + std::to_string(dims) + " dimensions");
      return 1;
    }
    std::vector<int> sizes;
    for (int i = 0; i < dims; ++i) {
      if (shape[i] < 1 || shape[i] > (1 << 30)) {
        set_message(message, "an input dimension of " + std::to_string(shape[i]));
        return 1;
      }
      sizes.push_back(static_cast<int>(shape[i]));
    }
    // setInput keeps a reference to the caller's floats only until forward() returns.
    const cv::Mat blob(dims, sizes.data(), CV_32F, const_cast<float*>(input));
    net->net.setInput(blob);
    const std::string name = output_name != nullptr ? output_name : "";
    cv::Mat result = name.empty() ? net->net.forward() : net->net.forward(name);
    if (result.depth() != CV_32F) {
      result.convertTo(result, CV_32F);
    }
    if (!result.isContinuous()) {
      result = result.clone();
    }
    if (result.dims > kDnnMaxDims) {
      set_message(message, "an output of " + std::to_string(result.dims) + " dimensions");
      return 1;
    }
    net->output = result;
    output->dims = result.dims;
    for (int i = 0; i < result.dims; ++i) {
      output->shape[i] = result.size[i];
    }
    output->data = net->output.ptr<float>();
    return 0;
  } catch (const cv::Exception& e) {
    set_message(message, e);
  } catch (const std::exception& e) {
    set_message(message, e.what());
  } catch (...) {
    set_message(message, "unknown failure");
  }
  return 1;
}

__attribute__((visibility("default"))) void eq_dnn_free(DnnNet* net) {
  delete net;
}

}  // extern "C"

}  // namespace eq::plugin
