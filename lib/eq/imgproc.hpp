#pragma once
// The imgproc operations eq-tools needs, reached through the imgproc plug-in eq_imgproc.so
// (eq/plugin/imgproc_abi.hpp), which is loaded with dlopen on the first call: a tool whose
// frames only take right-angle turns neither links nor loads opencv_imgproc.
//
// The plug-in is searched for like the other plug-ins (eq/plugin_library.hpp) and loaded once
// per process, thread-safely. Each operation is the OpenCV call it names, with the same results;
// each throws eq::Error when the plug-in is missing ("cannot turn an image by 45 degrees: the
// imgproc plug-in eq_imgproc.so was not found (searched: ...)") or OpenCV fails.

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "eq/plugin/imgproc_abi.hpp"

namespace eq {

constexpr const char* kImgprocPluginName = "eq_imgproc.so";

struct ImgprocPlugin {
  std::string path;     // the file loaded; empty when none was
  std::string problem;  // when none was: why (see eq::PluginLibrary::problem)
  plugin::ImgprocWarpAffineFn warp_affine = nullptr;
  plugin::ImgprocResizeFn resize = nullptr;
  plugin::ImgprocCvtColorFn cvt_color = nullptr;
  plugin::ImgprocDrawFn draw = nullptr;
  plugin::ImgprocTextSizeFn text_size = nullptr;

  bool loaded() const { return warp_affine != nullptr; }
};

// Looks for eq_imgproc.so in `folders` and loads the first that works.
ImgprocPlugin load_imgproc_plugin(const std::vector<std::string>& folders);
// The process's plug-in: load_imgproc_plugin(plugin_search_path()) on the first call.
const ImgprocPlugin& imgproc_plugin();

// cv::warpAffine(src, out, map, size, interpolation, BORDER_CONSTANT, Scalar::all(fill)), `map`
// taking source pixel coordinates to output ones. `what` begins the message of a failure
// ("turn an image by 45 degrees").
cv::Mat warp_affine(const cv::Mat& src, const cv::Matx23d& map, cv::Size size, int interpolation,
                    double fill, const std::string& what);
// cv::resize(src, dst, size, 0, 0, interpolation); src and dst may be the same matrix.
void resize(const cv::Mat& src, cv::Mat& dst, cv::Size size, int interpolation);
// cv::cvtColor(src, dst, code); src and dst may be the same matrix.
void cvt_color(const cv::Mat& src, cv::Mat& dst, int code);

// Drawing, for pictures made for people (eq-check's contact sheets). Colours are in the
// image's channel order; `line_type` is cv::LINE_8 or cv::LINE_AA; a thickness of cv::FILLED
// fills. Text is one line in cv::FONT_HERSHEY_SIMPLEX, `at` the start of its baseline.
void draw_text(cv::Mat& image, const std::string& text, cv::Point at, double font_scale,
               const cv::Scalar& colour, int thickness, int line_type);
// The width and height of `text` as draw_text draws it (cv::getTextSize).
cv::Size text_size(const std::string& text, double font_scale, int thickness);
void draw_circle(cv::Mat& image, cv::Point centre, int radius, const cv::Scalar& colour,
                 int thickness, int line_type);
// cv::arrowedLine from `tail` to `tip`, the head `tip_length` of the arrow's length.
void draw_arrow(cv::Mat& image, cv::Point tail, cv::Point tip, const cv::Scalar& colour,
                int thickness, int line_type, double tip_length);
// cv::rectangle(image, box, colour, thickness): the outline just inside `box`.
void draw_rectangle(cv::Mat& image, const cv::Rect& box, const cv::Scalar& colour, int thickness);

}  // namespace eq
