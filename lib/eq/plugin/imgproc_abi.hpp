#pragma once
// The C interface of the imgproc plug-in, eq_imgproc.so (eq_imgproc.cpp).
//
// Loading libopencv_imgproc costs about 7 ms of every process's start-up here (relocations and
// its static tables), and the per-frame path of the exact groups (C1, C2, C4, D1, D2, D4 on
// their grid) never calls it: right-angle turns are cv::transpose and cv::flip, in core. So
// the tools do not link imgproc; the few calls that need it (warpAffine for the other angles,
// resize and cvtColor for ONNX pre-processing) reach it through this plug-in, which
// eq/imgproc.hpp loads with dlopen on first use; so do eq-check's contact sheets, for their
// drawing (text, marks, outlines). The plug-in and the program link the same
// libopencv_core, so a cv::Mat crosses the boundary as it is. No function throws.

namespace cv {
class Mat;
}

namespace eq::plugin {

constexpr int kImgprocAbiVersion = 2;

// One thing drawn on an image (eq_imgproc_draw). Coordinates are pixels of the image.
struct ImgprocShape {
  enum Kind { text = 0, circle = 1, arrow = 2, rectangle = 3 };
  int kind = text;
  int x0 = 0, y0 = 0;  // text: the baseline's start; circle: the centre; arrow: the tail;
                       // rectangle: the top-left corner
  int x1 = 0, y1 = 0;  // arrow: the tip; rectangle: the bottom-right corner (inclusive)
  double colour[4] = {0, 0, 0, 0};
  int thickness = 1;             // cv::FILLED (-1) fills a circle or rectangle
  int line_type = 8;             // cv::LINE_8, or cv::LINE_AA (16)
  int radius = 0;                // circle
  double tip_length = 0.1;       // arrow: of the arrow's length
  double font_scale = 1.0;       // text, in cv::FONT_HERSHEY_SIMPLEX
  const char* string = nullptr;  // text: one line, NUL-terminated
};

struct ImgprocMessage {
  char text[512] = {};  // why a call failed, one line
};

extern "C" {
// The plug-in's kImgprocAbiVersion; the loader refuses a plug-in of another version.
int eq_imgproc_abi_version();
// cv::warpAffine(*src, *dst, map, Size(width, height), interpolation, BORDER_CONSTANT,
// Scalar::all(fill)), `map` the 2x3 matrix src -> dst in row-major order. Returns 0, or
// nonzero with `message` filled.
int eq_imgproc_warp_affine(const cv::Mat* src, cv::Mat* dst, const double* map, int width,
                           int height, int interpolation, double fill, ImgprocMessage* message);
// cv::resize(*src, *dst, Size(width, height), 0, 0, interpolation). Returns 0, or nonzero with
// `message` filled.
int eq_imgproc_resize(const cv::Mat* src, cv::Mat* dst, int width, int height, int interpolation,
                      ImgprocMessage* message);
// cv::cvtColor(*src, *dst, code). Returns 0, or nonzero with `message` filled.
int eq_imgproc_cvt_color(const cv::Mat* src, cv::Mat* dst, int code, ImgprocMessage* message);
// Draws `shape` on *image (cv::putText, cv::circle, cv::arrowedLine or cv::rectangle). Returns
// 0, or nonzero with `message` filled.
int eq_imgproc_draw(cv::Mat* image, const ImgprocShape* shape, ImgprocMessage* message);
// The size of `string` drawn by cv::putText in cv::FONT_HERSHEY_SIMPLEX at `font_scale` and
// `thickness` (cv::getTextSize): *width and *height in pixels. Returns 0, or nonzero with
// `message` filled.
int eq_imgproc_text_size(const char* string, double font_scale, int thickness, int* width,
                         int* height, ImgprocMessage* message);
}

using ImgprocWarpAffineFn = int (*)(const cv::Mat*, cv::Mat*, const double*, int, int, int, double,
                                    ImgprocMessage*);
using ImgprocResizeFn = int (*)(const cv::Mat*, cv::Mat*, int, int, int, ImgprocMessage*);
using ImgprocCvtColorFn = int (*)(const cv::Mat*, cv::Mat*, int, ImgprocMessage*);
using ImgprocDrawFn = int (*)(cv::Mat*, const ImgprocShape*, ImgprocMessage*);
using ImgprocTextSizeFn = int (*)(const char*, double, int, int*, int*, ImgprocMessage*);

}  // namespace eq::plugin
