#pragma once
// The canonicalizer audit (eq-check canon): conventions section 4, properties 1 and 2.
//
// For every input image I and every element g of the group, the audit draws g . I with the
// library's Orbit and canonicalizes I and g . I with the scorer (pipeline.hpp), then checks
//   invariance   canon(g . I) == canon(I): byte for byte when the orbit is exact; otherwise the
//                mean absolute difference over all samples must be <= the image tolerance
//                (default 1.0 grey level), and the largest difference is reported;
//   consistency  g_est(g . I) == g * g_est(I), skipped (and counted as ambiguous) when the record
//                of I or of g . I is ambiguous.
// Every record's margin (I's and each g . I's) is kept, for the distribution of margins over
// the audit (margins.hpp), and the ambiguous cases are listed by image: the elements g whose
// record of g . I is ambiguous, and the elements tied for the best score of I (a near-symmetric
// input has several).
//
// With a translation canonicalizer (--translate) the turned copies g . I are drawn from the
// input's own orbit (pipeline.hpp), consistency also asks that the whole maps compose
// (to_canonical(g . I) * g == to_canonical(I), shift included), and the audit adds the shifts:
// I is put in a frame kShiftMargin pixels larger on every side, F, and moved in it by each d of
// audit_shifts(), shift_d F (nothing leaves the frame); then
//   invariance   canon(shift_d F) == canon(F) byte for byte (for every group: the centred canvas
//                is the same, so even interpolated orbits are the same);
//   consistency  to_canonical(shift_d F) * translation(d) == to_canonical(F).
// Such failures have element -1 and the shift d.

#include <optional>
#include <string>
#include <vector>

#include "eq/canon.hpp"
#include "eq/check/contact_sheet.hpp"
#include "eq/check/inputs.hpp"
#include "eq/check/verdict.hpp"
#include "eq/io/frame.hpp"
#include "eq/orbit.hpp"
#include "eq/score/scorer.hpp"

namespace eq::check {

struct CanonAuditOptions {
  OrbitSpec spec;
  double tie_tolerance = kDefaultTieTolerance;
  double image_tolerance = kDefaultImageTolerance;
  io::Limits limits;
};

struct CanonFailure {
  int element = 0;
  std::string property;     // "invariance" or "consistency"
  double difference = 0.0;  // invariance: mean absolute difference (inf for different sizes)
  int expected_g_est = 0;   // consistency: g * g_est(I)
  int found_g_est = 0;      //              g_est(g . I)
  cv::Point shift;          // a translation case's d (element -1); (0, 0) for a turn
};

// How far the translation cases move the input, and the frame that leaves room for it.
constexpr int kShiftMargin = 2;
std::vector<cv::Point> audit_shifts();

struct CanonImageResult {
  std::string image;
  cv::Size size;
  bool exact = true;
  int elements = 0;
  int invariance_failures = 0;
  int consistency_failures = 0;
  int ambiguous = 0;
  int shifts = 0;  // translation cases checked
  std::optional<double> min_margin;
  double max_difference = 0.0;
  int element = 0;  // i* of I
  std::vector<CanonFailure> failures;
  std::optional<double> margin;         // of I's record; none for a one-element group
  bool input_ambiguous = false;         // I's record is ambiguous
  std::vector<int> tied;                // elements within the tie tolerance of I's best score
  std::vector<int> ambiguous_elements;  // the g whose record of g . I is ambiguous
  std::vector<double> margins;          // every record's margin: I's, then each g . I's
};

struct CanonAudit {
  CanonAuditOptions options;
  std::string scorer_name;
  std::vector<CanonImageResult> images;

  long violations() const;  // invariance plus consistency failures
};

// Audits one image. With a `sheet`, adds the image's row to it: every element g . I, the
// canonical element i* outlined in green, the elements that fail a property in red.
CanonImageResult audit_canonicalizer(const cv::Mat& image, const std::string& label,
                                     const CanonAuditOptions& options, Scorer& scorer,
                                     ContactSheet* sheet = nullptr);

// Audits every input image (inputs.hpp). Throws eq::Error for unreadable input.
CanonAudit run_canon_audit(const InputSet& inputs, const CanonAuditOptions& options, Scorer& scorer,
                           ContactSheet* sheet = nullptr);

// The elements whose score is within `tie_tolerance` of the best, in index order.
std::vector<int> tied_elements(const std::vector<double>& scores, double tie_tolerance);

// The mean absolute difference of two images' samples; +inf when their size or type differ.
double mean_absolute_difference(const cv::Mat& a, const cv::Mat& b);

}  // namespace eq::check
