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

}  // namespace eq
