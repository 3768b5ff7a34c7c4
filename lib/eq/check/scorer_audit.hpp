#pragma once
// The scorer audit (eq-check scorer): is a scorer that is claimed equivariant equivariant?
//
// A scorer gives s_j(I) = score(g_j . I) for every element j (conventions section 3). Since
// g_j . (g . I) = (g_j g) . I, an equivariant scorer's scores of a turned copy are the scores of
// I permuted:
//     s_j(g . I) == s_{j g}(I)     for every element g and j, with j g = Group::compose(j, g).
// (For the activations a of a regular field, "I looks like orientation k", the same identity
// reads a_k(g . I) == a_{g^-1 k}(I), because s_i = a_{i^-1}.) Any scorer that scores each
// element on its own (a function of the element image alone) is equivariant on exact orbits;
// one that mixes the orbit's elements, reads them in a fixed order, or outputs activations as
// scores is not, and the audit says by how much.
//
// For every input image I and every element g, g . I is drawn by the library's Orbit and scored
// on its own canvas (pipeline.hpp, turned_spec). The deviation of case (I, g) is
// max_j |s_j(g . I) - s_{j g}(I)|, in score units. Per element g the audit keeps the largest
// deviation over all images, where it was seen (image, j, found and expected score), and how
// many images were beyond the tolerance: by default 1e-9 when the orbit is exact (scores of a
// grid permutation should be permuted, not recomputed) and 1e-3 when it interpolates, plus
// 1e-5 times the largest |s_j(I)| of the image (the round-off of a float32 network, which sums
// the same products in another order on a turned input).

#include <optional>
#include <string>
#include <vector>

#include "eq/check/inputs.hpp"
#include "eq/io/frame.hpp"
#include "eq/orbit.hpp"
#include "eq/score/scorer.hpp"

namespace eq::check {

inline constexpr double kExactScoreTolerance = 1e-9;
inline constexpr double kInexactScoreTolerance = 1e-3;
inline constexpr double kRelativeScoreTolerance = 1e-5;

struct ScorerAuditOptions {
  OrbitSpec spec;
  std::optional<double> tolerance;  // none: the default for the orbit (see above)
  io::Limits limits;
};

// The index of g_j g: where s_j(g . I) is found among the scores of I.
int permuted_index(const Group& group, int g, int j);

struct ElementDeviation {
  int element = 0;             // g
  long cases = 0;              // images checked
  long beyond = 0;             // images whose deviation is beyond the tolerance
  double max_deviation = 0.0;  // over all images and j (+inf for a non-finite score)
  std::string worst_image;     // where the largest deviation is (empty while it is 0)
  int worst_index = 0;         // its j
  double found = 0.0;          // s_j(g . I)
  double expected = 0.0;       // s_{j g}(I)
};

struct ScorerAudit {
  ScorerAuditOptions options;
  std::string scorer_name;
  int images = 0;
  int inexact_images = 0;
  double min_tolerance = 0.0;  // the tolerances the cases were judged against
  double max_tolerance = 0.0;
  std::vector<ElementDeviation> elements;  // one per group element, in index order

  long violations() const;  // (image, element) cases beyond tolerance
};

class ScorerAuditor {
 public:
  // `scorer` must outlive the auditor.
  ScorerAuditor(ScorerAuditOptions options, Scorer& scorer);
  // Scores I and every g . I; throws eq::Error (a scorer failure) naming the image.
  void add_image(const cv::Mat& image, const std::string& label);
  const ScorerAudit& result() const { return m_audit; }

 private:
  ScorerAudit m_audit;
  Scorer& m_scorer;
};

// Audits every input image (inputs.hpp).
ScorerAudit run_scorer_audit(const InputSet& inputs, const ScorerAuditOptions& options,
                             Scorer& scorer);

}  // namespace eq::check
