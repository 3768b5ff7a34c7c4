#pragma once
// The features of the fitted scorer (fitted.hpp): what a linear model sees of one image.
//
// An image is first reduced to integer grey levels: the sum of its colour channels (alpha, the
// last channel of gray+alpha and RGBA images, is left out); float images are quantized to
// 2^16 levels of the largest magnitude of that sum (NaN counts as 0). Two blocks follow, both
// pooled over an area-weighted grid: grid cell j of n along an axis of L pixels covers
// [j L / n, (j + 1) L / n) in continuous coordinates (pixel x covers [x, x + 1)), and a pixel
// counts in a cell with the length of their overlap. The weights n * overlap are integers, and
// the grid is symmetric about the centre ((L - 1) / 2), like the pixel grid itself.
//   thumbnail    T x T cells: the mean grey level of each cell, then standardized over the
//                thumbnail (mean 0, standard deviation 1; all 0 for a flat image). T*T values,
//                row-major.
//   orientation  C x C cells of B bins each (B a multiple of 8): central-difference gradients
//                (edge pixels repeated at the border), binned by their direction as displayed
//                (counter-clockwise from +x, y up), weighted by |gx| + |gy|; a gradient exactly
//                on a bin boundary (an axis or a diagonal) counts half in each of the two bins.
//                Bins within an octant are decided from min(|gx|,|gy|) / max(|gx|,|gy|) alone.
//                The counts are divided by their total and square-rooted (unit L2 norm), then
//                scaled by sqrt(C*C*B). C*C*B values, index (cell_y * C + cell_x) * B + bin.
// All sums are exact integers (64-bit), and the standardization sums values in sorted order,
// so the features of an image turned by a quarter turn or mirrored are exactly the features
// of the image with their indices permuted (feature_permutation()), bit for bit: the exact
// elements of an orbit get their features by permutation, never by recomputation.

#include <Eigen/Dense>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <vector>

#include "eq/group.hpp"
#include "eq/orbit.hpp"

namespace eq {

struct FeatureSpec {
  int thumbnail = 12;    // T, 0 for no thumbnail block
  int cells = 4;         // C, 0 for no orientation block
  int orientations = 8;  // B, a positive multiple of 8 when cells > 0

  static constexpr int kMaxGrid = 64;
  static constexpr int kMaxOrientations = 64;

  int thumbnail_size() const { return thumbnail * thumbnail; }
  int dimension() const { return thumbnail * thumbnail + cells * cells * orientations; }
  // Throws eq::UsageError naming the bad value: T and C in [0, kMaxGrid], not both 0, B a
  // multiple of 8 in [8, kMaxOrientations].
  void validate() const;
  bool operator==(const FeatureSpec& other) const = default;
};

// {"thumbnail":T,"cells":C,"orientations":B}
nlohmann::json to_json(const FeatureSpec& spec);

// The integer grey levels of an image (see above): CV_32SC1 of the image's size.
cv::Mat grey_levels(const cv::Mat& image);

// The features of one image as it stands (dimension() values).
Eigen::VectorXd image_features(const cv::Mat& image, const FeatureSpec& spec);

// How element `index` of `group`, when it permutes the image's grid (a quarter turn or mirror
// of a square image, or a half turn or mirror of any image), permutes the features:
// features(g . I)[j] == features(I)[permutation[j]].
std::vector<int> feature_permutation(const FeatureSpec& spec, const Group& group, int index);

// The features of every element of `orbit`, one row per element in element order. Elements
// that permute the canvas's pixels get the canvas image's features permuted; the others
// (interpolated rotations, quarter turns of a non-square canvas) are computed from their images.
Eigen::MatrixXd orbit_features(const Orbit& orbit, const FeatureSpec& spec);

}  // namespace eq
