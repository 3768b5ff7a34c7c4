#include "eq/serve/equivariant_step.hpp"

#include "eq/action/calibration.hpp"
#include "eq/canon.hpp"
#include "eq/diagnostics.hpp"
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

bool ActionMapper::approximate() const {
  return !approximation().empty();
}

std::string ActionMapper::approximation() const {
  const action::Calibration* calibration = m_schema.calibration();
  return calibration && m_schema.needs_world() ? calibration->approximation : std::string();
}

void LayoutNotes::note(const std::string& pointer, const std::vector<std::int64_t>& shape,
                       ImageLayout read, ImageLayout asked) {
  if (shape.size() != 3) {
    return;
  }
  {
    const std::lock_guard<std::mutex> lock(m_mutex);
    if (!m_said.insert(pointer).second) {
      return;
    }
  }
  const std::string dims = std::to_string(shape[0]) + " x " + std::to_string(shape[1]) + " x " +
                           std::to_string(shape[2]);
  warn(pointer + ": " + dims + " read as " +
       (read == ImageLayout::chw ? "C x H x W (channels first)" : "H x W x C (channels last)") +
       (asked == ImageLayout::detect ? ", detected (--layout hwc or chw says otherwise)"
                                     : " (--layout " + layout_name(asked) + ")"));
}

}  // namespace eq::serve
