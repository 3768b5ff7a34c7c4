#pragma once
// Canonicalization: the argmax over the orbit with the tie rule, and the transform record
// (conventions section 3).
//
// The selected element is i* = argmax_i s_i. Candidates whose score lies within the tie
// tolerance of the maximum are tied; among them the one whose element image is smallest in
// lexicographic order of its pixel values (row-major, channels interleaved, compared as numbers
// of the image's type) wins, and among identical images the lowest index. That order does not
// depend on the input's orientation, so for exact groups the canonical image of g . I equals
// that of I byte for byte, even for symmetric inputs. `margin` is the best score minus the
// runner-up's; the record is `ambiguous` when the margin is within the tolerance.

#include <string>
#include <vector>

#include "eq/orbit.hpp"
#include "eq/record.hpp"
#include "eq/score/scorer.hpp"

namespace eq {

constexpr double kDefaultTieTolerance = 1e-9;

// Compares images of one type and size value by value: <0, 0 or >0 like memcmp.
int compare_pixels(const cv::Mat& a, const cv::Mat& b);

struct Selection {
  int element = 0;
  std::optional<double> margin;  // none when the orbit has one element
  bool ambiguous = false;
  std::vector<int> tied;  // the candidates within the tolerance of the maximum, in index order
};

// Selects the canonical element; `scores` must have one finite value per element.
Selection select_element(const Orbit& orbit, const std::vector<double>& scores,
                         double tie_tolerance);

// The whole record for `orbit` given its scores: selection plus geometry.
TransformRecord canonicalize(const Orbit& orbit, const std::vector<double>& scores,
                             const std::string& scorer_name, double tie_tolerance);

// The tolerance that ties `scores` of `scorer`: `requested` (--tie-tolerance), raised to the
// scorer's floor (Scorer::tie_floor: 0 for the exact built-in scorers, a few float32 ulps of
// the scores' scale for networks). The record's tie_tolerance is this value.
double effective_tie_tolerance(const Scorer& scorer, const std::vector<double>& scores,
                               double requested);
// canonicalize() with the scorer's name and effective tolerance.
TransformRecord canonicalize(const Orbit& orbit, const std::vector<double>& scores,
                             const Scorer& scorer, double requested_tolerance);

}  // namespace eq
