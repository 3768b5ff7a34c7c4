#include "eq/orbit.hpp"

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "eq/diagnostics.hpp"
#include "eq/error.hpp"
#include "eq/imgproc.hpp"

namespace eq {
namespace {

constexpr double kGridTolerance = 1e-9;

bool near_integer(double v) {
  return std::abs(v - std::round(v)) <= kGridTolerance;
}

int rounded(double v) {
  return static_cast<int>(std::lround(v));
}

// Copies `source` into `target` (already filled) with its pixel (0, 0) at `shift`, clipped.
void paste_shifted(const cv::Mat& source, cv::Mat& target, cv::Point shift) {
  const cv::Rect target_rect(cv::Point(0, 0), target.size());
  const cv::Rect placed = cv::Rect(shift, source.size()) & target_rect;
  if (placed.empty())
    return;
  source(cv::Rect(placed.tl() - shift, placed.size())).copyTo(target(placed));
}

// An exact grid permutation: the linear part L = D * S, S the identity or the axis swap, D a
// diagonal of signs, done with cv::transpose and cv::flip, followed by an integer shift.
cv::Mat permute_grid(const cv::Mat& image, const Affine2& map, cv::Size size, double fill) {
  const Eigen::Matrix2d l = map.linear();
  const bool swap = std::abs(l(0, 0)) < 0.5;
  cv::Mat turned;
  if (swap) {
    cv::transpose(image, turned);
  } else {
    turned = image;
  }
  const bool flip_x = (swap ? l(0, 1) : l(0, 0)) < 0;
  const bool flip_y = (swap ? l(1, 0) : l(1, 1)) < 0;
  if (flip_x || flip_y) {
    cv::Mat flipped;
    cv::flip(turned, flipped, flip_x && flip_y ? -1 : (flip_x ? 1 : 0));
    turned = flipped;
  }
  // `turned` holds pixel p at D S p + t0 with t0 from the flips; the map wants D S p + b.
  const cv::Point t0(flip_x ? turned.cols - 1 : 0, flip_y ? turned.rows - 1 : 0);
  const cv::Point shift = cv::Point(rounded(map.offset().x()), rounded(map.offset().y())) - t0;
  if (shift == cv::Point(0, 0) && turned.size() == size) {
    return turned.data == image.data ? image.clone() : turned;
  }
  cv::Mat out(size, image.type(), cv::Scalar::all(fill));
  paste_shifted(turned, out, shift);
  return out;
}

}  // namespace

Interpolation parse_interpolation(const std::string& name) {
  if (name == "bilinear")
    return Interpolation::bilinear;
  if (name == "nearest")
    return Interpolation::nearest;
  throw UsageError("unknown interpolation " + quote(name) +
                   did_you_mean(name, {"bilinear", "nearest"}) + "; known: bilinear, nearest");
}

std::string to_string(Interpolation interpolation) {
  return interpolation == Interpolation::nearest ? "nearest" : "bilinear";
}

bool is_grid_permutation(const Affine2& map) {
  const Eigen::Matrix2d l = map.linear();
  for (int r = 0; r < 2; ++r) {
    int nonzero = 0;
    for (int c = 0; c < 2; ++c) {
      const double v = std::abs(l(r, c));
      if (v > kGridTolerance && std::abs(v - 1.0) > kGridTolerance)
        return false;
      if (v > 0.5)
        ++nonzero;
    }
    if (nonzero != 1)
      return false;
  }
  // Both rows on one column is singular, not a permutation.
  if (std::abs(l(0, 0)) > 0.5 && std::abs(l(1, 0)) > 0.5)
    return false;
  if (std::abs(l(0, 1)) > 0.5 && std::abs(l(1, 1)) > 0.5)
    return false;
  return near_integer(map.offset().x()) && near_integer(map.offset().y());
}

void check_actable(const cv::Mat& image) {
  if (image.empty())
    throw Error("the image is empty");
  const int depth = image.depth();
  if (depth != CV_8U && depth != CV_16U && depth != CV_32F) {
    throw Error("images must be 8-bit, 16-bit or 32-bit float, not OpenCV depth " +
                std::to_string(depth));
  }
  if (image.channels() < 1 || image.channels() > 4) {
    throw Error("images must have 1 to 4 channels, not " + std::to_string(image.channels()));
  }
}

ElementGeometry element_geometry(const OrbitSpec& spec, cv::Size input, int index) {
  return element_geometry(spec, make_canvas(input, spec.canvas), index);
}

ElementGeometry element_geometry(const OrbitSpec& spec, const Canvas& canvas, int index) {
  const Affine2 turn = Affine2::about(spec.group.linear(index), canvas.centre());
  return {index, turn * canvas.placement(), canvas.size, is_grid_permutation(turn)};
}

cv::Mat warp_image(const cv::Mat& image, const Affine2& map, cv::Size size,
                   Interpolation interpolation, double fill) {
  check_actable(image);
  if (is_grid_permutation(map))
    return permute_grid(image, map, size, fill);
  const int flags = interpolation == Interpolation::nearest ? cv::INTER_NEAREST : cv::INTER_LINEAR;
  return eq::warp_affine(image, map.to_cv(), size, flags, fill,
                         "turn an image by an angle off the pixel grid");
}

void apply_disk_mask(cv::Mat& image, double fill) {
  const double cx = (image.cols - 1) / 2.0;
  const double cy = (image.rows - 1) / 2.0;
  const double radius = std::min(image.cols, image.rows) / 2.0;
  cv::Mat outside(image.size(), CV_8U, cv::Scalar(0));
  for (int y = 0; y < image.rows; ++y) {
    auto* row = outside.ptr<unsigned char>(y);
    for (int x = 0; x < image.cols; ++x) {
      const double dx = x - cx;
      const double dy = y - cy;
      row[x] = dx * dx + dy * dy > radius * radius ? 255 : 0;
    }
  }
  image.setTo(cv::Scalar::all(fill), outside);
}

cv::Mat act_on_canvas(const cv::Mat& canvas_image, const OrbitSpec& spec, const Canvas& canvas,
                      int index) {
  const Affine2 turn = Affine2::about(spec.group.linear(index), canvas.centre());
  cv::Mat out = warp_image(canvas_image, turn, canvas.size, spec.interpolation, spec.fill);
  if (spec.disk_mask && !is_grid_permutation(turn))
    apply_disk_mask(out, spec.fill);
  return out;
}

Orbit::Orbit(const cv::Mat& image, const OrbitSpec& spec)
    : Orbit(image, spec,
            centring_shift(image, make_canvas(image.size(), spec.canvas), spec.translation,
                           spec.fill)) {}

Orbit::Orbit(const cv::Mat& image, const OrbitSpec& spec, cv::Point shift)
    : m_spec(spec), m_canvas(make_canvas(image.size(), spec.canvas).shifted(shift)) {
  check_actable(image);
  m_canvas_image = place_on_canvas(image, m_canvas, spec.fill);
  if (spec.disk_mask) {
    if (m_canvas_image.data == image.data)
      m_canvas_image = m_canvas_image.clone();
    apply_disk_mask(m_canvas_image, spec.fill);
  }
  m_elements.resize(static_cast<std::size_t>(size()));
}

const cv::Mat& Orbit::element(int index) const {
  if (index == 0)
    return m_canvas_image;
  auto& slot = m_elements.at(static_cast<std::size_t>(index));
  if (!slot)
    slot = act_on_canvas(m_canvas_image, m_spec, m_canvas, index);
  return *slot;
}

}  // namespace eq
