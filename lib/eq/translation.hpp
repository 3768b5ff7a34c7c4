#pragma once
// Translation canonicalization, the other half of SE(2): a point of the image that moves with
// its content is brought to the centre of the canvas by an integer shift, and the rotation is
// then chosen on the centred canvas. Both go into one transform: to_canonical =
// turn(i*) * translation(offset + shift), where offset is the canvas policy's placement.
//
// Each pixel p weighs w(p) = sum over channels c of |v_c(p) - background|, where background is
// the canvas fill value (the value of "nothing there"); NaN and infinite samples weigh 0.
//   mass        t = sum w(p) p / sum w(p), the centre of mass of the weights
//   foreground  t = the centroid of the pixels with w(p) > 0 (any channel differs from the
//               background)
//   peak        t = the centroid of the pixels of the largest weight (the brightest pixel, or
//               the middle of several tied for brightest)
// The shift is s = round(c - t), c = ((S_x - 1) / 2, (S_y - 1) / 2) the canvas centre and t on
// the canvas. An exact half (c - t = k + 1/2 on an axis: t lands half a pixel before or after
// the centre whatever the shift) is decided by the other two points, in the order mass,
// foreground, peak: t lands on the side away from the first of them whose coordinate differs
// from t's, so that point lies towards the centre. Only when all three coincide on that axis is
// the half rounded away from zero. An image in which nothing weighs anything is not shifted.
// Pixels the shift pushes off the canvas are cut; the pixels it uncovers are the fill.
//
// Exactness. The sums are integers: the weights themselves for 8- and 16-bit images with an
// integral background, and otherwise each weight quantised to 2^-20 of the image's largest
// weight (a per-pixel rule, so it does not depend on where the pixel is). t is the ratio of
// two exact integers, and s and its tie-break are decided exactly, so nothing depends on the
// order in which pixels are visited. Hence, for content that stays inside the image:
//   moving the content by an integer d   gives shift s - d, and the same centred canvas;
//   an exact element g (on a square canvas) gives shift R_g s, and g . (the centred canvas),
// because the rule is the same after negating or swapping the axes, and the tie-breaking points
// move with the content. So canon(g . shift_d(I)) == canon(I) byte for byte, and the estimated
// transforms compose. The one exception is a half on an axis where all three points coincide
// (content symmetric about t along that axis, such as a single pixel): rounding away from zero
// then commutes with turns but not with every shift, and canon(shift_d(I)) may come out moved by
// one pixel unless that move is itself in the group's orbit.

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "eq/canvas.hpp"

namespace eq {

enum class Translation { none, mass, foreground, peak };

// Parses "none", "mass", "foreground" or "peak"; throws eq::UsageError with a suggestion.
Translation parse_translation(const std::string& name);
std::string to_string(Translation translation);
std::vector<std::string> translation_names();

// The point t of `image` in its own pixel coordinates, or nothing when no pixel weighs
// anything (or for Translation::none). For reports and tests; the shift is computed exactly.
std::optional<cv::Point2d> centring_point(const cv::Mat& image, Translation mode,
                                          double background);

// The integer shift that moves the point of `image`, placed on `canvas` at canvas.offset, to the
// canvas centre; (0, 0) when no pixel weighs anything or for Translation::none.
cv::Point centring_shift(const cv::Mat& image, const Canvas& canvas, Translation mode,
                         double background);

}  // namespace eq
