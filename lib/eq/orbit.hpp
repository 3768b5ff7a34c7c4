#pragma once
// The orbit of an image under a group: every element g acting on the image about the centre
// of the canvas (conventions section 2).
//
// Element i of an orbit is g_i . I drawn on the canvas. Its geometry (the affine map from input
// pixels to element pixels) depends only on the group, the canvas policy and the input size.
// Elements that permute the grid (quarter turns on a canvas that allows them) are exact: made
// by cv::flip and cv::rotate, no interpolation, lossless. Other elements are made with
// cv::warpAffine (bilinear for images, nearest for label or depth maps) and are marked inexact.
// An optional disk mask fills every pixel outside the disk inscribed in the canvas, so that
// approximate rotations do not bring corners in or out of view.
// With a translation canonicalizer (translation.hpp) the input is first moved on the canvas by
// the integer shift that brings its centring point to the canvas centre; every element then
// turns that centred canvas about its centre.
//
// Images: 8-bit, 16-bit or 32-bit float, 1 to 4 channels, in the file's channel order.

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "eq/canvas.hpp"
#include "eq/group.hpp"
#include "eq/transform.hpp"
#include "eq/translation.hpp"

namespace eq {

enum class Interpolation { bilinear, nearest };
Interpolation parse_interpolation(const std::string& name);
std::string to_string(Interpolation interpolation);

struct OrbitSpec {
  Group group = Group(false, 4);
  CanvasPolicy canvas = CanvasPolicy::square;
  double fill = 0.0;
  Interpolation interpolation = Interpolation::bilinear;
  bool disk_mask = false;
  Translation translation = Translation::none;
};

struct ElementGeometry {
  int index = 0;
  Affine2 to_element;  // input pixel -> pixel of element `index` on the canvas
  cv::Size size;       // the canvas size
  bool exact = true;   // a pure permutation of pixels (see above)
};

// The geometry of element `index` for an input placed on `canvas` (shift included).
ElementGeometry element_geometry(const OrbitSpec& spec, const Canvas& canvas, int index);
// The same for an input of `input` pixels placed without a shift. `exact` is the same with or
// without one.
ElementGeometry element_geometry(const OrbitSpec& spec, cv::Size input, int index);

// Checks that the library can act on this image (depth, channels, size); throws eq::Error.
void check_actable(const cv::Mat& image);

class Orbit {
 public:
  // Places `image` on the canvas, moved by the spec's translation canonicalizer (and masks it).
  // Throws eq::Error for images it cannot act on.
  Orbit(const cv::Mat& image, const OrbitSpec& spec);
  // The same with the shift given instead of found (to turn a further image, e.g. a height map,
  // or to apply a recorded transform, exactly as the first one was).
  Orbit(const cv::Mat& image, const OrbitSpec& spec, cv::Point shift);

  const OrbitSpec& spec() const { return m_spec; }
  const Group& group() const { return m_spec.group; }
  int size() const { return m_spec.group.order(); }
  const Canvas& canvas() const { return m_canvas; }
  // The input on the canvas: element 0.
  const cv::Mat& canvas_image() const { return m_canvas_image; }

  ElementGeometry geometry(int index) const { return element_geometry(m_spec, m_canvas, index); }
  // Element `index`, made on first use and kept.
  const cv::Mat& element(int index) const;

 private:
  OrbitSpec m_spec;
  Canvas m_canvas;
  cv::Mat m_canvas_image;
  mutable std::vector<std::optional<cv::Mat>> m_elements;
};

// Acts with element `index` on an image that is already on `canvas` (used by Orbit and to turn
// further images, e.g. a height map, with a known transform).
cv::Mat act_on_canvas(const cv::Mat& canvas_image, const OrbitSpec& spec, const Canvas& canvas,
                      int index);

// Applies any affine map to an image, producing `size` pixels: exact (index permutation) when
// the map is a grid permutation onto `size`, otherwise by warpAffine with `interpolation`.
cv::Mat warp_image(const cv::Mat& image, const Affine2& map, cv::Size size,
                   Interpolation interpolation, double fill);

// Fills every pixel outside the disk inscribed in the image (in place).
void apply_disk_mask(cv::Mat& image, double fill);

}  // namespace eq

namespace eq {
// True when `map` sends pixel centres to pixel centres by a signed permutation of the axes and
// an integer shift (the entries of the linear part are 0 or +-1 to 1e-9, the shift integral).
bool is_grid_permutation(const Affine2& map);
}  // namespace eq
