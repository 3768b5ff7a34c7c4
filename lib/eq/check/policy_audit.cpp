#include "eq/check/policy_audit.hpp"

#include "eq/check/inputs.hpp"
#include "eq/check/pipeline.hpp"
#include "eq/error.hpp"

namespace eq::check {

long PolicyAudit::violations() const {
  long n = 0;
  for (const auto& f : fields)
    n += f.beyond();
  return n;
}

PolicyAuditor::PolicyAuditor(PolicyAuditOptions options, const action::Schema& schema,
                             Policy& policy, Scorer& scorer)
    : m_schema(schema), m_policy(policy), m_scorer(scorer) {
  m_audit.options = std::move(options);
  m_audit.scorer_name = m_scorer.name();
}

nlohmann::ordered_json PolicyAuditor::action_for(const cv::Mat& image, const OrbitSpec& spec,
                                                 const std::string& context) {
  if (m_audit.options.raw)
    return m_policy.act(image, context);
  const Canonicalized canonical =
      canonicalize_image(image, spec, m_scorer, m_audit.options.tie_tolerance);
  const nlohmann::ordered_json action =
      m_policy.act(canonical.image, "the canonical image of " + context);
  try {
    return m_schema.apply(action, canonical.record.from_canonical);
  } catch (const Error& e) {
    throw Error("the policy's action for the canonical image of " + context + ": " + e.what());
  }
}

FieldStatistics& PolicyAuditor::field(const action::FieldDistance& distance) {
  auto [it, added] = m_field_index.try_emplace(distance.path, m_audit.fields.size());
  if (added)
    m_audit.fields.emplace_back(distance.path, distance.type, distance.unit);
  return m_audit.fields[it->second];
}

void PolicyAuditor::add_image(const cv::Mat& image, const std::string& label) {
  const PolicyAuditOptions& options = m_audit.options;
  const Orbit orbit(image, options.spec);
  const bool exact = orbit_exact(options.spec, image.size());
  const Group& group = orbit.group();
  m_policy.forget();

  const std::string name = quote(label);
  const nlohmann::ordered_json base = action_for(image, options.spec, name + " as given");
  const OrbitSpec turned = turned_spec(options.spec);
  for (int g = 0; g < orbit.size(); ++g) {
    const std::string context = name + " turned by element " + describe_element(group, g);
    const nlohmann::ordered_json found = action_for(orbit.element(g), turned, context);
    nlohmann::ordered_json expected;
    std::vector<action::FieldDistance> distances;
    try {
      expected = m_schema.apply(base, orbit.geometry(g).to_element);
      distances = m_schema.compare(found, expected);
    } catch (const Error& e) {
      throw Error("comparing the actions for " + context + ": " + e.what());
    }
    for (const auto& d : distances) {
      FieldStatistics& stats = field(d);
      if (stats.add(d.distance, tolerance_for(d.unit, options.tolerances, exact), {label, g})) {
        stats.set_worst_detail({{"expected", expected}, {"found", found}});
      }
    }
    ++m_audit.cases;
  }
  ++m_audit.images;
  if (!exact)
    ++m_audit.inexact_images;
}

PolicyAudit PolicyAuditor::result() const {
  PolicyAudit audit = m_audit;
  audit.policy_runs = m_policy.runs();
  audit.cache_hits = m_policy.cache_hits();
  return audit;
}

PolicyAudit run_policy_audit(const std::vector<std::string>& paths,
                             const PolicyAuditOptions& options, const action::Schema& schema,
                             Policy& policy, Scorer& scorer) {
  PolicyAuditor auditor(options, schema, policy, scorer);
  for_each_frame(paths, options.limits,
                 [&](const InputFrame& frame) { auditor.add_image(frame.image, frame.label); });
  return auditor.result();
}

}  // namespace eq::check
