#include "eq/check/canon_audit.hpp"

#include <algorithm>
#include <cstdio>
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

std::string format_margin(double margin) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", margin);
  return text;
}

// Matrices that agree to this are the same map (their entries are small integers or halves).
constexpr double kMapTolerance = 1e-6;

// The input moved by `by` inside a frame `margin` pixels larger on every side.
cv::Mat moved_in_frame(const cv::Mat& image, int margin, cv::Point by, double fill) {
  cv::Mat frame(image.rows + 2 * margin, image.cols + 2 * margin, image.type(),
                cv::Scalar::all(fill));
  image.copyTo(frame(cv::Rect(cv::Point(margin, margin) + by, image.size())));
  return frame;
}

// The translation half of the audit (see the header): canon(shift_d F) == canon(F) byte for
// byte, and to_canonical(shift_d F) * translation(d) == to_canonical(F).
void audit_translations(const cv::Mat& image, const CanonAuditOptions& options, Scorer& scorer,
                        CanonImageResult& result) {
  const cv::Mat framed = moved_in_frame(image, kShiftMargin, {0, 0}, options.spec.fill);
  const Canonicalized base =
      canonicalize_image(framed, options.spec, scorer, options.tie_tolerance);
  for (const cv::Point by : audit_shifts()) {
    const cv::Mat moved = moved_in_frame(image, kShiftMargin, by, options.spec.fill);
    const Canonicalized other =
        canonicalize_image(moved, options.spec, scorer, options.tie_tolerance);
    ++result.shifts;
    if (!identical(base.image, other.image)) {
      ++result.invariance_failures;
      result.failures.push_back(
          {-1, "invariance", mean_absolute_difference(base.image, other.image), 0, 0, by});
      continue;
    }
    if (base.record.ambiguous || other.record.ambiguous)
      continue;
    const Affine2 composed = other.record.to_canonical * Affine2::translation(by.x, by.y);
    if (composed.distance(base.record.to_canonical) > kMapTolerance) {
      ++result.consistency_failures;
      result.failures.push_back(
          {-1, "consistency", 0.0, base.record.element, other.record.element, by});
    }
  }
}

}  // namespace

std::vector<cv::Point> audit_shifts() {
  return {{1, 0}, {0, 1}, {-1, 0}, {0, -1}, {2, -1}, {-2, 2}, {1, 2}};
}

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
                                     const CanonAuditOptions& options, Scorer& scorer,
                                     ContactSheet* sheet) {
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
  result.margin = base.record.margin;
  result.input_ambiguous = base.record.ambiguous;
  result.tied = tied_elements(base.record.scores, base.record.tie_tolerance);
  if (base.record.margin)
    result.margins.push_back(*base.record.margin);
  lower_margin(result.min_margin, base.record.margin);

  const bool translates = options.spec.translation != Translation::none;
  std::optional<Orbit> own_orbit;  // the input's own orbit, needed only when it is centred
  if (translates)
    own_orbit.emplace(image, input_orbit_spec(options.spec));
  const Orbit& input_orbit = own_orbit ? *own_orbit : orbit;
  for (int g = 0; g < orbit.size(); ++g) {
    const cv::Mat& turned_input = input_orbit.element(g);
    const Canonicalized other =
        canonicalize_image(turned_input, turned, scorer, options.tie_tolerance);
    lower_margin(result.min_margin, other.record.margin);
    if (other.record.margin)
      result.margins.push_back(*other.record.margin);
    if (other.record.ambiguous)
      result.ambiguous_elements.push_back(g);

    const bool same = identical(base.image, other.image);
    const double difference = same ? 0.0 : mean_absolute_difference(base.image, other.image);
    result.max_difference = std::max(result.max_difference, difference);
    if (result.exact ? !same : !(difference <= options.image_tolerance)) {
      ++result.invariance_failures;
      result.failures.push_back({g, "invariance", difference, 0, 0, {}});
    }

    if (base.record.ambiguous || other.record.ambiguous) {
      ++result.ambiguous;
      continue;
    }
    const int expected = group.compose(g, base.record.g_est());
    const int found = other.record.g_est();
    // With a shift, the whole map must compose too: I -> g . I -> canonical equals I -> canonical.
    const bool maps_compose = !translates || !result.exact ||
                              (other.record.to_canonical * input_orbit.geometry(g).to_element)
                                      .distance(base.record.to_canonical) <= kMapTolerance;
    if (expected != found || !maps_compose) {
      ++result.consistency_failures;
      result.failures.push_back({g, "consistency", 0.0, expected, found, {}});
    }
  }
  if (translates)
    audit_translations(image, options, scorer, result);
  if (sheet) {
    std::vector<SheetTile> tiles;
    for (int g = 0; g < orbit.size(); ++g) {
      SheetTile tile{orbit.element(g), describe_element(group, g), g == result.element, false, {}};
      for (const auto& f : result.failures)
        tile.failed = tile.failed || f.element == g;
      tiles.push_back(std::move(tile));
    }
    std::string title = label + ": canonical element " + std::to_string(result.element);
    if (result.margin)
      title += ", margin " + format_margin(*result.margin);
    if (result.input_ambiguous || !result.ambiguous_elements.empty())
      title += ", AMBIGUOUS";
    if (!result.failures.empty())
      title += ", " + std::to_string(result.failures.size()) + " failures";
    sheet->add_row(title, tiles);
  }
  return result;
}

std::vector<int> tied_elements(const std::vector<double>& scores, double tie_tolerance) {
  std::vector<int> tied;
  if (scores.empty())
    return tied;
  const double best = *std::max_element(scores.begin(), scores.end());
  for (std::size_t i = 0; i < scores.size(); ++i) {
    if (scores[i] >= best - tie_tolerance)
      tied.push_back(static_cast<int>(i));
  }
  return tied;
}

CanonAudit run_canon_audit(const InputSet& inputs, const CanonAuditOptions& options, Scorer& scorer,
                           ContactSheet* sheet) {
  CanonAudit audit;
  audit.options = options;
  audit.scorer_name = scorer.name();
  for_each_input(inputs, options.limits, [&](const InputFrame& frame) {
    audit.images.push_back(audit_canonicalizer(frame.image, frame.label, options, scorer, sheet));
  });
  return audit;
}

}  // namespace eq::check
