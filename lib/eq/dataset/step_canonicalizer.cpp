#include "eq/dataset/step_canonicalizer.hpp"

#include "eq/action/calibration.hpp"
#include "eq/canon.hpp"
#include "eq/error.hpp"
#include "eq/orbit.hpp"

namespace eq::dataset {

StepCanonicalizer::StepCanonicalizer(const DatasetOptions& options, int workers)
    : m_spec(options.orbit.spec()), m_tie_tolerance(options.scoring.tie_tolerance) {
  if (!options.schema.empty())
    m_schema = action::Schema::from_argument(options.schema);
  m_schema.append(action::Schema::from_shorthands(options.fields));
  if (m_schema.needs_bounds())
    throw UsageError("the schema's normalisation needs bounds, which eq-dataset does not take");
  for (int i = 0; i < workers; ++i)
    m_scorers.push_back(options.scoring.make());
}

TransformRecord StepCanonicalizer::canonicalize(std::vector<cv::Mat>& images,
                                                const std::vector<std::string>& names, int worker,
                                                const std::string& where) const {
  TransformRecord record;
  try {
    const Orbit orbit(images.at(0), m_spec);
    Scorer& scorer = *m_scorers.at(static_cast<std::size_t>(worker));
    record = eq::canonicalize(orbit, scorer.score(orbit), scorer, m_tie_tolerance);
    images[0] = orbit.element(record.element);  // shared, not copied: the orbit goes
  } catch (const Error& e) {
    throw Error(where + " " + quote(names.at(0)) + ": " + e.what());
  }
  for (std::size_t i = 1; i < images.size(); ++i) {
    const std::string what = where + " " + quote(names.at(i));
    check_fits(record, images[i].size(), what);
    try {
      const Orbit other(images[i], m_spec, record.shift);
      images[i] = other.element(record.element);
    } catch (const Error& e) {
      throw Error(what + ": " + e.what());
    }
  }
  return record;
}

action::Json StepCanonicalizer::map_step(const action::Json& step, const TransformRecord& record,
                                         const std::string& where) const {
  try {
    return m_schema.apply(step, action::frame_map_for(record, true, m_schema.calibration()));
  } catch (const Error& e) {
    throw Error(where + ": " + e.what());
  }
}

}  // namespace eq::dataset
