#pragma once
// The canvas on which every element of one orbit is drawn (conventions section 2).
//
// All elements of an orbit have the canvas's size. The input is placed on the canvas at an
// integer offset and the rest is filled. Policies:
//   square   pad, centred, to a square of side max(W, H) (the default). Quarter turns are exact.
//   keep     keep W x H. A quarter turn of a non-square image crops and fills; it is exact only
//            when W - H is even (otherwise pixel centres fall between pixels and are interpolated).
//   diagonal pad, centred, to a square of side ceil(sqrt(W^2 + H^2)), so that no input pixel
//            leaves the canvas under any rotation (for approximate groups such as C8).
// Centred offsets round down: offset = (side - W) / 2 in integers. A translation canonicalizer
// (translation.hpp) adds an integer shift to the offset; the input may then reach past the
// canvas, and what lies outside is cut.

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "eq/transform.hpp"

namespace eq {

enum class CanvasPolicy { square, keep, diagonal };

// Parses "square", "keep" or "diagonal"; throws eq::UsageError with a suggestion otherwise.
CanvasPolicy parse_canvas_policy(const std::string& name);
std::string to_string(CanvasPolicy policy);
std::vector<std::string> canvas_policy_names();

struct Canvas {
  cv::Size input;    // W x H of the image
  cv::Size size;     // the canvas
  cv::Point offset;  // where the input's pixel (0, 0) lands on the canvas (shift included)
  cv::Point shift;   // the part of offset that a translation canonicalizer added

  // The same canvas with the input moved by `by` more.
  Canvas shifted(cv::Point by) const { return {input, size, offset + by, shift + by}; }

  // Input pixel -> canvas pixel (a pure translation).
  Affine2 placement() const { return Affine2::translation(offset.x, offset.y); }
  // ((W-1)/2, (H-1)/2) of the canvas: the only centre that maps the grid onto itself.
  Eigen::Vector2d centre() const { return {(size.width - 1) / 2.0, (size.height - 1) / 2.0}; }
};

// Throws eq::Error for an empty input size.
Canvas make_canvas(cv::Size input, CanvasPolicy policy);

// The image placed on the canvas, the rest set to `fill` in every channel; the parts of the
// image that fall outside the canvas are cut.
cv::Mat place_on_canvas(const cv::Mat& image, const Canvas& canvas, double fill);

}  // namespace eq
