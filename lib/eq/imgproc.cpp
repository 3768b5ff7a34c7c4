#include "eq/imgproc.hpp"

#include "eq/error.hpp"
#include "eq/plugin_library.hpp"

namespace eq {
namespace {

const ImgprocPlugin& loaded_plugin(const std::string& what) {
  const ImgprocPlugin& plugin = imgproc_plugin();
  if (!plugin.loaded()) {
    throw Error("cannot " + what + ": " + plugin.problem);
  }
  return plugin;
}

void check(int status, const plugin::ImgprocMessage& message, const std::string& what) {
  if (status != 0) {
    throw Error("cannot " + what + ": " + message.text);
  }
}

}  // namespace

ImgprocPlugin load_imgproc_plugin(const std::vector<std::string>& folders) {
  const PluginLibrary library = open_plugin(
      kImgprocPluginName, "imgproc", "eq_imgproc_abi_version", plugin::kImgprocAbiVersion,
      {"eq_imgproc_warp_affine", "eq_imgproc_resize", "eq_imgproc_cvt_color"}, folders);
  ImgprocPlugin plugin;
  plugin.path = library.path;
  plugin.problem = library.problem;
  if (library.loaded()) {
    plugin.warp_affine =
        reinterpret_cast<plugin::ImgprocWarpAffineFn>(library.symbol("eq_imgproc_warp_affine"));
    plugin.resize = reinterpret_cast<plugin::ImgprocResizeFn>(library.symbol("eq_imgproc_resize"));
    plugin.cvt_color =
        reinterpret_cast<plugin::ImgprocCvtColorFn>(library.symbol("eq_imgproc_cvt_color"));
  }
  return plugin;
}

const ImgprocPlugin& imgproc_plugin() {
  static const ImgprocPlugin plugin = load_imgproc_plugin(plugin_search_path());
  return plugin;
}

cv::Mat warp_affine(const cv::Mat& src, const cv::Matx23d& map, cv::Size size, int interpolation,
                    double fill, const std::string& what) {
  const ImgprocPlugin& plugin = loaded_plugin(what);
  cv::Mat out;
  plugin::ImgprocMessage message;
  check(plugin.warp_affine(&src, &out, map.val, size.width, size.height, interpolation, fill,
                           &message),
        message, what);
  return out;
}

void resize(const cv::Mat& src, cv::Mat& dst, cv::Size size, int interpolation) {
  const std::string what = "resize an image";
  const ImgprocPlugin& plugin = loaded_plugin(what);
  plugin::ImgprocMessage message;
  check(plugin.resize(&src, &dst, size.width, size.height, interpolation, &message), message, what);
}

void cvt_color(const cv::Mat& src, cv::Mat& dst, int code) {
  const std::string what = "convert an image's colours";
  const ImgprocPlugin& plugin = loaded_plugin(what);
  plugin::ImgprocMessage message;
  check(plugin.cvt_color(&src, &dst, code, &message), message, what);
}

}  // namespace eq
