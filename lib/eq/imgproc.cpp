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
      {"eq_imgproc_warp_affine", "eq_imgproc_resize", "eq_imgproc_cvt_color", "eq_imgproc_draw",
       "eq_imgproc_text_size"},
      folders);
  ImgprocPlugin plugin;
  plugin.path = library.path;
  plugin.problem = library.problem;
  if (library.loaded()) {
    plugin.warp_affine =
        reinterpret_cast<plugin::ImgprocWarpAffineFn>(library.symbol("eq_imgproc_warp_affine"));
    plugin.resize = reinterpret_cast<plugin::ImgprocResizeFn>(library.symbol("eq_imgproc_resize"));
    plugin.cvt_color =
        reinterpret_cast<plugin::ImgprocCvtColorFn>(library.symbol("eq_imgproc_cvt_color"));
    plugin.draw = reinterpret_cast<plugin::ImgprocDrawFn>(library.symbol("eq_imgproc_draw"));
    plugin.text_size =
        reinterpret_cast<plugin::ImgprocTextSizeFn>(library.symbol("eq_imgproc_text_size"));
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

namespace {

void draw(cv::Mat& image, plugin::ImgprocShape shape, const cv::Scalar& colour) {
  const std::string what = "draw on an image";
  const ImgprocPlugin& plugin = loaded_plugin(what);
  for (int i = 0; i < 4; ++i)
    shape.colour[i] = colour[i];
  plugin::ImgprocMessage message;
  check(plugin.draw(&image, &shape, &message), message, what);
}

}  // namespace

void draw_text(cv::Mat& image, const std::string& text, cv::Point at, double font_scale,
               const cv::Scalar& colour, int thickness, int line_type) {
  plugin::ImgprocShape shape;
  shape.kind = plugin::ImgprocShape::text;
  shape.x0 = at.x;
  shape.y0 = at.y;
  shape.font_scale = font_scale;
  shape.thickness = thickness;
  shape.line_type = line_type;
  shape.string = text.c_str();
  draw(image, shape, colour);
}

cv::Size text_size(const std::string& text, double font_scale, int thickness) {
  const std::string what = "measure a text";
  const ImgprocPlugin& plugin = loaded_plugin(what);
  plugin::ImgprocMessage message;
  cv::Size size;
  check(plugin.text_size(text.c_str(), font_scale, thickness, &size.width, &size.height, &message),
        message, what);
  return size;
}

void draw_circle(cv::Mat& image, cv::Point centre, int radius, const cv::Scalar& colour,
                 int thickness, int line_type) {
  plugin::ImgprocShape shape;
  shape.kind = plugin::ImgprocShape::circle;
  shape.x0 = centre.x;
  shape.y0 = centre.y;
  shape.radius = radius;
  shape.thickness = thickness;
  shape.line_type = line_type;
  draw(image, shape, colour);
}

void draw_arrow(cv::Mat& image, cv::Point tail, cv::Point tip, const cv::Scalar& colour,
                int thickness, int line_type, double tip_length) {
  plugin::ImgprocShape shape;
  shape.kind = plugin::ImgprocShape::arrow;
  shape.x0 = tail.x;
  shape.y0 = tail.y;
  shape.x1 = tip.x;
  shape.y1 = tip.y;
  shape.thickness = thickness;
  shape.line_type = line_type;
  shape.tip_length = tip_length;
  draw(image, shape, colour);
}

void draw_rectangle(cv::Mat& image, const cv::Rect& box, const cv::Scalar& colour, int thickness) {
  plugin::ImgprocShape shape;
  shape.kind = plugin::ImgprocShape::rectangle;
  shape.x0 = box.x;
  shape.y0 = box.y;
  shape.x1 = box.x + box.width - 1;
  shape.y1 = box.y + box.height - 1;
  shape.thickness = thickness;
  shape.line_type = 8;
  draw(image, shape, colour);
}

}  // namespace eq
