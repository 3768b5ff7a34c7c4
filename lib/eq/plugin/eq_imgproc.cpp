// eq_imgproc.so: OpenCV's imgproc behind the C interface of imgproc_abi.hpp, loaded by the tools
// only when they turn by an angle off the grid, pre-process images for an ONNX network or draw
// eq-check's contact sheets.
#include <cstdio>
#include <exception>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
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

__attribute__((visibility("default"))) int eq_imgproc_draw(cv::Mat* image,
                                                           const ImgprocShape* shape,
                                                           ImgprocMessage* message) {
  return guarded(message, [&] {
    const ImgprocShape& s = *shape;
    const cv::Scalar colour(s.colour[0], s.colour[1], s.colour[2], s.colour[3]);
    const cv::Point from(s.x0, s.y0), to(s.x1, s.y1);
    switch (s.kind) {
      case ImgprocShape::text:
        cv::putText(*image, s.string ? s.string : "", from, cv::FONT_HERSHEY_SIMPLEX, s.font_scale,
                    colour, s.thickness, s.line_type);
        return;
      case ImgprocShape::circle:
        cv::circle(*image, from, s.radius, colour, s.thickness, s.line_type);
        return;
      case ImgprocShape::arrow:
        cv::arrowedLine(*image, from, to, colour, s.thickness, s.line_type, 0, s.tip_length);
        return;
      case ImgprocShape::rectangle:
        cv::rectangle(*image, from, to, colour, s.thickness, s.line_type);
        return;
    }
    throw std::invalid_argument("unknown shape kind " + std::to_string(s.kind));
  });
}

__attribute__((visibility("default"))) int eq_imgproc_text_size(const char* string,
                                                                double font_scale, int thickness,
                                                                int* width, int* height,
                                                                ImgprocMessage* message) {
  return guarded(message, [&] {
    int baseline = 0;
    const cv::Size size =
        cv::getTextSize(string, cv::FONT_HERSHEY_SIMPLEX, font_scale, thickness, &baseline);
    *width = size.width;
    *height = size.height;
  });
}

}  // extern "C"

}  // namespace eq::plugin
