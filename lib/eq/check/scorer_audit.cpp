#include "eq/check/scorer_audit.hpp"

#include <cmath>
#include <limits>

#include "eq/check/pipeline.hpp"
#include "eq/error.hpp"

namespace eq::check {
namespace {

// |a - b|, with any non-finite score counting as infinitely far.
double deviation(double a, double b) {
  if (!std::isfinite(a) || !std::isfinite(b))
    return std::numeric_limits<double>::infinity();
  return std::abs(a - b);
}

std::vector<double> scores_of(Scorer& scorer, const Orbit& orbit, const std::string& what) {
  std::vector<double> scores;
  try {
    scores = scorer.score(orbit);
  } catch (const Error& e) {
    throw Error("scoring " + what + ": " + e.what());
  }
  if (static_cast<int>(scores.size()) != orbit.size()) {
    throw Error("the scorer gave " + std::to_string(scores.size()) + " scores for " + what +
                ", an orbit of " + std::to_string(orbit.size()) + " elements");
  }
  return scores;
}

}  // namespace

int permuted_index(const Group& group, int g, int j) {
  return group.compose(j, g);
}

long ScorerAudit::violations() const {
  long n = 0;
  for (const auto& e : elements)
    n += e.beyond;
  return n;
}

ScorerAuditor::ScorerAuditor(ScorerAuditOptions options, Scorer& scorer) : m_scorer(scorer) {
  m_audit.options = std::move(options);
  m_audit.scorer_name = scorer.name();
  for (int g = 0; g < m_audit.options.spec.group.order(); ++g) {
    ElementDeviation e;
    e.element = g;
    m_audit.elements.push_back(e);
  }
}

void ScorerAuditor::add_image(const cv::Mat& image, const std::string& label) {
  const ScorerAuditOptions& options = m_audit.options;
  const Orbit orbit(image, options.spec);
  const Group& group = orbit.group();
  const bool exact = orbit_exact(options.spec, image.size());
  const std::string name = quote(label);
  const std::vector<double> base = scores_of(m_scorer, orbit, name);
  double largest = 0.0;
  for (double s : base)
    largest = std::max(largest, std::abs(s));
  // The default allows the round-off of a single-precision network, relative to its scores.
  const double tolerance = options.tolerance.value_or(
      (exact ? kExactScoreTolerance : kInexactScoreTolerance) + kRelativeScoreTolerance * largest);
  if (m_audit.images == 0) {
    m_audit.min_tolerance = m_audit.max_tolerance = tolerance;
  } else {
    m_audit.min_tolerance = std::min(m_audit.min_tolerance, tolerance);
    m_audit.max_tolerance = std::max(m_audit.max_tolerance, tolerance);
  }
  // The elements are on the canvas (and centred) already: their orbits must not move them again.
  OrbitSpec turned = turned_spec(options.spec);
  turned.translation = Translation::none;
  for (int g = 0; g < orbit.size(); ++g) {
    const Orbit turned_orbit(orbit.element(g), turned);
    const std::vector<double> scores = scores_of(
        m_scorer, turned_orbit, name + " turned by element " + describe_element(group, g));
    ElementDeviation& e = m_audit.elements[static_cast<std::size_t>(g)];
    double worst = 0.0;
    for (int j = 0; j < orbit.size(); ++j) {
      const double found = scores[static_cast<std::size_t>(j)];
      const double expected = base[static_cast<std::size_t>(permuted_index(group, g, j))];
      const double d = deviation(found, expected);
      worst = std::max(worst, d);
      if (d > e.max_deviation) {
        e.max_deviation = d;
        e.worst_image = label;
        e.worst_index = j;
        e.found = found;
        e.expected = expected;
      }
    }
    ++e.cases;
    if (!(worst <= tolerance))
      ++e.beyond;
  }
  ++m_audit.images;
  if (!exact)
    ++m_audit.inexact_images;
}

ScorerAudit run_scorer_audit(const InputSet& inputs, const ScorerAuditOptions& options,
                             Scorer& scorer) {
  ScorerAuditor auditor(options, scorer);
  for_each_input(inputs, options.limits,
                 [&](const InputFrame& frame) { auditor.add_image(frame.image, frame.label); });
  return auditor.result();
}

}  // namespace eq::check
