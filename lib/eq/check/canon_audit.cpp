#include "eq/check/canon_audit.hpp"

#include <algorithm>
#include <cstring>
#include <limits>

#include "eq/canon.hpp"
#include "eq/check/inputs.hpp"
#include "eq/check/pipeline.hpp"

namespace eq::check {
namespace {

bool identical(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type())
    return false;
  const std::size_t row_bytes = a.cols * a.elemSize();
  for (int y = 0; y < a.rows; ++y) {
    if (std::memcmp(a.ptr(y), b.ptr(y), row_bytes) != 0)
      return false;
  }
  return true;
}

void lower_margin(std::optional<double>& lowest, const std::optional<double>& margin) {
  if (margin && (!lowest || *margin < *lowest))
    lowest = margin;
}

}  // namespace

double mean_absolute_difference(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type())
    return std::numeric_limits<double>::infinity();
  if (a.empty())
    return 0.0;
  const double samples = static_cast<double>(a.total()) * a.channels();
  return cv::norm(a, b, cv::NORM_L1) / samples;
}

long CanonAudit::violations() const {
  long n = 0;
  for (const auto& image : images)
    n += image.invariance_failures + image.consistency_failures;
  return n;
}

CanonImageResult audit_canonicalizer(const cv::Mat& image, const std::string& label,
                                     const CanonAuditOptions& options, Scorer& scorer) {
  const Orbit orbit(image, options.spec);
  const Group& group = orbit.group();
  const Canonicalized base = canonicalize_orbit(orbit, scorer, options.tie_tolerance);
  const OrbitSpec turned = turned_spec(options.spec);

  CanonImageResult result;
  result.image = label;
  result.size = image.size();
  result.exact = orbit_exact(options.spec, image.size());
  result.elements = orbit.size();
  result.element = base.record.element;
  lower_margin(result.min_margin, base.record.margin);

  for (int g = 0; g < orbit.size(); ++g) {
    const Canonicalized other =
        canonicalize_image(orbit.element(g), turned, scorer, options.tie_tolerance);
    lower_margin(result.min_margin, other.record.margin);

    const bool same = identical(base.image, other.image);
    const double difference = same ? 0.0 : mean_absolute_difference(base.image, other.image);
    result.max_difference = std::max(result.max_difference, difference);
    if (result.exact ? !same : !(difference <= options.image_tolerance)) {
      ++result.invariance_failures;
      result.failures.push_back({g, "invariance", difference, 0, 0});
    }

    if (base.record.ambiguous || other.record.ambiguous) {
      ++result.ambiguous;
      continue;
    }
    const int expected = group.compose(g, base.record.g_est());
    const int found = other.record.g_est();
    if (expected != found) {
      ++result.consistency_failures;
      result.failures.push_back({g, "consistency", 0.0, expected, found});
    }
  }
  return result;
}

CanonAudit run_canon_audit(const std::vector<std::string>& paths, const CanonAuditOptions& options,
                           Scorer& scorer) {
  CanonAudit audit;
  audit.options = options;
  audit.scorer_name = scorer.name();
  for_each_frame(paths, options.limits, [&](const InputFrame& frame) {
    audit.images.push_back(audit_canonicalizer(frame.image, frame.label, options, scorer));
  });
  return audit;
}

}  // namespace eq::check
