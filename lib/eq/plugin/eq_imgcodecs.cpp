// eq_imgcodecs.so: OpenCV's imgcodecs behind the C interface of imgcodecs_abi.hpp, loaded by
// the tools only when they meet an image in a format they do not decode themselves.
#include <climits>
#include <cstdio>
#include <exception>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "eq/plugin/imgcodecs_abi.hpp"

namespace eq::plugin {
namespace {

void set_message(ImgcodecsResult* result, const char* message) {
  std::snprintf(result->message, sizeof result->message, "%s", message);
}

}  // namespace

extern "C" {

__attribute__((visibility("default"))) int eq_imgcodecs_abi_version() {
  return kImgcodecsAbiVersion;
}

// cv::imdecode has no way to ask for the size first; OpenCV checks its own limit
// (OPENCV_IO_MAX_IMAGE_PIXELS) before allocating, and the caller checks the headers it can
// parse, so only the decoded size is checked here.
__attribute__((visibility("default"))) void eq_imgcodecs_decode(const unsigned char* data,
                                                                std::size_t size,
                                                                std::uint64_t max_pixels,
                                                                cv::Mat* out,
                                                                ImgcodecsResult* result) {
  *result = ImgcodecsResult{};
  try {
    if (size > static_cast<std::size_t>(INT_MAX)) {
      set_message(result, "the image is larger than 2 GiB");
      return;
    }
    const cv::Mat bytes(1, static_cast<int>(size), CV_8U, const_cast<unsigned char*>(data));
    cv::Mat image = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
    if (image.empty()) {
      set_message(result, "OpenCV's imgcodecs could not decode it");
      return;
    }
    const std::uint64_t width = static_cast<std::uint64_t>(image.cols);
    const std::uint64_t height = static_cast<std::uint64_t>(image.rows);
    if (width * height > max_pixels) {
      result->status = kImgcodecsTooLarge;
      result->width = width;
      result->height = height;
      return;
    }
    const int depth = image.depth();
    const bool convertible = depth == CV_8U || depth == CV_16U || depth == CV_32F;
    if (convertible && image.channels() == 3) {
      cv::cvtColor(image, image, cv::COLOR_BGR2RGB);
    }
    if (convertible && image.channels() == 4) {
      cv::cvtColor(image, image, cv::COLOR_BGRA2RGBA);
    }
    *out = image;
    result->status = kImgcodecsDecoded;
  } catch (const cv::Exception& e) {
    set_message(result, e.err.c_str());
  } catch (const std::exception& e) {
    set_message(result, e.what());
  } catch (...) {
    set_message(result, "unknown failure");
  }
}

}  // extern "C"

}  // namespace eq::plugin
