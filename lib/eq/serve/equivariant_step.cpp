#include "eq/serve/equivariant_step.hpp"

#include "eq/action/calibration.hpp"
#include "eq/canon.hpp"
#include "eq/error.hpp"

namespace eq::serve {

Canonicalizer::Canonicalizer(const OrbitSpec& spec, std::unique_ptr<Scorer> scorer,
                             double tie_tolerance)
    : m_spec(spec), m_scorer(std::move(scorer)), m_tie_tolerance(tie_tolerance) {}

CanonicalView Canonicalizer::canonicalize(const cv::Mat& image) {
  Orbit orbit(image, m_spec);
  std::vector<double> scores;
  TransformRecord record;
  {
    const std::lock_guard<std::mutex> lock(m_mutex);
    scores = m_scorer->score(orbit);
    check_scores(scores, orbit.size(), "the scorer " + quote(m_scorer->name()));
    record = canonicalize_orbit(orbit, scores);
  }
  return {record, orbit.element(record.element)};
}

TransformRecord Canonicalizer::canonicalize_orbit(const Orbit& orbit,
                                                  const std::vector<double>& scores) const {
  return eq::canonicalize(orbit, scores, *m_scorer, m_tie_tolerance);
}

cv::Mat Canonicalizer::turn_like(const cv::Mat& image, const TransformRecord& record) const {
  const Orbit orbit(image, m_spec, record.shift);
  return orbit.element(record.element).clone();
}

action::Json ActionMapper::to_observation(const action::Json& canonical,
                                          const TransformRecord& record) const {
  const action::FrameMap map = action::frame_map_for(record, false, m_schema.calibration());
  return m_schema.apply(canonical, map);
}

}  // namespace eq::serve
