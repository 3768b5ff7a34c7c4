// eq_imgproc.so: OpenCV's imgproc behind the C interface of imgproc_abi.hpp, loaded by the tools
// only when they turn by an angle off the grid or pre-process images for an ONNX network.
#include <cstdio>
#include <exception>
#include <opencv2/imgproc.hpp>
#include <string>

#include "eq/plugin/imgproc_abi.hpp"

namespace eq::plugin {
namespace {

// One line: OpenCV's messages may span lines.
void set_message(ImgprocMessage* message, const std::string& text) {
  std::string line;
  for (const char c : text) {
    line += c == '\n' || c == '\r' || c == '\t' ? ' ' : c;
  }
  std::snprintf(message->text, sizeof message->text, "%s", line.c_str());
}

// Runs `call`, turning any exception into a message and a nonzero status.
template <class Call>
int guarded(ImgprocMessage* message, Call call) {
  try {
    call();
    return 0;
  } catch (const cv::Exception& e) {
    set_message(message, e.err.empty() ? std::string(e.what()) : e.err);
  } catch (const std::exception& e) {
    set_message(message, e.what());
  } catch (...) {
    set_message(message, "unknown failure");
  }
  return 1;
}

}  // namespace

extern "C" {

__attribute__((visibility("default"))) int eq_imgproc_abi_version() {
  return kImgprocAbiVersion;
}

__attribute__((visibility("default"))) int eq_imgproc_warp_affine(const cv::Mat* src, cv::Mat* dst,
                                                                  const double* map, int width,
                                                                  int height, int interpolation,
                                                                  double fill,
                                                                  ImgprocMessage* message) {
  return guarded(message, [&] {
    const cv::Matx23d matrix(map);
    cv::warpAffine(*src, *dst, matrix, cv::Size(width, height), interpolation, cv::BORDER_CONSTANT,
                   cv::Scalar::all(fill));
  });
}

__attribute__((visibility("default"))) int eq_imgproc_resize(const cv::Mat* src, cv::Mat* dst,
                                                             int width, int height,
                                                             int interpolation,
                                                             ImgprocMessage* message) {
  return guarded(message,
                 [&] { cv::resize(*src, *dst, cv::Size(width, height), 0, 0, interpolation); });
}

__attribute__((visibility("default"))) int eq_imgproc_cvt_color(const cv::Mat* src, cv::Mat* dst,
                                                                int code, ImgprocMessage* message) {
  return guarded(message, [&] { cv::cvtColor(*src, *dst, code); });
}

}  // extern "C"

}  // namespace eq::plugin
