#pragma once
// The built-in default scorer: the direction of the image's first intensity moment.
//
// The intensity of a pixel is the sum of its channels (float images are first quantized to
// 2^24 levels of their largest magnitude, so that sums are exact integers). On the canvas, with
// doubled centred coordinates d(p) = 2p - (S - 1) (integers), the first moment is
// m = sum_p v(p) d(p) and the mass M = sum_p v(p). Element g_i gets the score
//     s_i = u . (A_i m) / (2 * M * S),
// A_i the element's linear part and u a fixed unit direction: "up" for C<N>, and up turned by
// pi/(2N) for D<N> (halfway between mirror axes, so that no two elements tie for a generic
// image). The score is the centroid's offset along u in canvas widths: within [-1, 1] (at most
// sqrt(2)/2 in magnitude, for light in a corner).
//
// For exact elements that permute the canvas (all of them on a square canvas; on a non-square
// keep canvas, quarter turns crop and are measured instead) the moment is computed once and
// turned by A_i, whose entries are 0 or +-1:
// integer arithmetic, so the scores of g . I are exactly the scores of I permuted, and
// canonical images are byte-identical across the orbit. Other elements are scored from their
// interpolated images.

#include "eq/score/scorer.hpp"

#include <Eigen/Dense>

namespace eq {

struct Moments {
  Eigen::Vector2d first;  // sum v(p) d(p), exact integers held in doubles where they fit
  double mass = 0.0;      // sum v(p)
};

// The moments of an image about its centre (see above).
Moments image_moments(const cv::Mat& image);

class MomentsScorer : public Scorer {
 public:
  std::string name() const override { return "moments"; }
  std::vector<double> score(const Orbit& orbit) override;
};

// The direction u for a group (see above), in pixel coordinates (y down).
Eigen::Vector2d moments_direction(const Group& group);

}  // namespace eq
