#include "eq/canvas.hpp"

#include <cmath>

#include "eq/diagnostics.hpp"
#include "eq/error.hpp"

namespace eq {

std::vector<std::string> canvas_policy_names() {
  return {"square", "keep", "diagonal"};
}

CanvasPolicy parse_canvas_policy(const std::string& name) {
  if (name == "square")
    return CanvasPolicy::square;
  if (name == "keep")
    return CanvasPolicy::keep;
  if (name == "diagonal")
    return CanvasPolicy::diagonal;
  throw UsageError("unknown canvas policy " + quote(name) +
                   did_you_mean(name, canvas_policy_names()) + "; known: square, keep, diagonal");
}

std::string to_string(CanvasPolicy policy) {
  switch (policy) {
    case CanvasPolicy::square:
      return "square";
    case CanvasPolicy::keep:
      return "keep";
    case CanvasPolicy::diagonal:
      return "diagonal";
  }
  return "square";
}

Canvas make_canvas(cv::Size input, CanvasPolicy policy) {
  if (input.width <= 0 || input.height <= 0) {
    throw Error("an image of " + std::to_string(input.width) + "x" + std::to_string(input.height) +
                " pixels has no canvas");
  }
  cv::Size size = input;
  if (policy == CanvasPolicy::square) {
    const int side = std::max(input.width, input.height);
    size = {side, side};
  } else if (policy == CanvasPolicy::diagonal) {
    const double diagonal = std::hypot(double(input.width), double(input.height));
    const int side = static_cast<int>(std::ceil(diagonal - 1e-9));
    size = {side, side};
  }
  return {input, size, {(size.width - input.width) / 2, (size.height - input.height) / 2}, {0, 0}};
}

cv::Mat place_on_canvas(const cv::Mat& image, const Canvas& canvas, double fill) {
  if (canvas.size == image.size() && canvas.offset == cv::Point(0, 0))
    return image;
  cv::Mat out(canvas.size, image.type(), cv::Scalar::all(fill));
  const cv::Rect placed =
      cv::Rect(canvas.offset, image.size()) & cv::Rect(cv::Point(0, 0), out.size());
  if (!placed.empty())
    image(cv::Rect(placed.tl() - canvas.offset, placed.size())).copyTo(out(placed));
  return out;
}

}  // namespace eq
