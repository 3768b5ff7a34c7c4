#include "eq/check/policy_audit.hpp"

#include <optional>

#include "eq/action/calibration.hpp"
#include "eq/action/map_field.hpp"
#include "eq/check/action_marks.hpp"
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
  for (const auto& f : m_schema.fields())
    m_has_map = m_has_map || f.type == "map";
  if (const action::Calibration* calibration = m_schema.calibration()) {
    m_audit.options.tolerances.world_per_pixel = calibration->pixel_size();
    m_audit.options.tolerances.world_approximation = calibration->approximation;
  }
  m_audit.scorer_name = m_scorer.name();
}

nlohmann::ordered_json PolicyAuditor::action_for(const cv::Mat& image, const OrbitSpec& spec,
                                                 const std::string& context, bool raw,
                                                 const action::Calibration* calibration,
                                                 TransformRecord* canonical_record) {
  if (raw)
    return m_policy.act(image, context);
  const Canonicalized canonical =
      canonicalize_image(image, spec, m_scorer, m_audit.options.tie_tolerance);
  if (canonical_record)
    *canonical_record = canonical.record;
  const nlohmann::ordered_json action =
      m_policy.act(canonical.image, "the canonical image of " + context);
  try {
    action::FrameMap map = action::frame_map_for(canonical.record, false, calibration);
    map.map_files = false;
    return m_schema.apply(action, map);
  } catch (const Error& e) {
    throw Error("the policy's action for the canonical image of " + context + ": " + e.what());
  }
}

FieldStatistics& PolicyAuditor::field(const action::FieldDistance& distance) {
  auto [it, added] = m_field_index.try_emplace(distance.label(), m_audit.fields.size());
  if (added)
    m_audit.fields.emplace_back(distance.path, distance.part, distance.type, distance.unit);
  return m_audit.fields[it->second];
}

std::vector<SheetTile> PolicyAuditor::check_orbit(const cv::Mat& image, const Orbit& orbit,
                                                  const std::string& label, bool raw,
                                                  bool counted) {
  const PolicyAuditOptions& options = m_audit.options;
  const bool exact = orbit_exact(options.spec, image.size());
  const Group& group = orbit.group();
  const std::string name = quote(label);
  const action::Calibration* calibration = m_schema.calibration();
  TransformRecord base_record;
  const nlohmann::ordered_json base =
      action_for(image, options.spec, name + " as given", raw, calibration, &base_record);
  const OrbitSpec turned = turned_spec(options.spec);
  // g . I itself: with a translation canonicalizer the orbit's elements are centred (and may
  // have lost pixels), so the turned inputs come from the input's own orbit.
  std::optional<Orbit> own_orbit;
  if (options.spec.translation != Translation::none)
    own_orbit.emplace(image, input_orbit_spec(options.spec));
  const Orbit& inputs = own_orbit ? *own_orbit : orbit;
  // The world of g . I: its pixels show the world the canvas shows (canvas_calibration), and
  // rho(g) of a world action turns it about the world point under the canvas centre, whatever
  // canonical canvas the schema names for the policy.
  std::optional<action::Calibration> turned_calibration;
  std::optional<action::Calibration> element_calibration;
  if (calibration) {
    turned_calibration =
        action::canvas_calibration(*calibration, make_record(inputs.spec(), inputs.canvas(), 0));
    element_calibration = *calibration;
    element_calibration->canonical.reset();
  }
  std::vector<SheetTile> tiles;
  for (int g = 0; g < orbit.size(); ++g) {
    const std::string context = name + " turned by element " + describe_element(group, g);
    TransformRecord found_record;
    const nlohmann::ordered_json found =
        action_for(inputs.element(g), turned, context, raw,
                   turned_calibration ? &*turned_calibration : nullptr, &found_record);
    nlohmann::ordered_json expected;
    std::vector<action::FieldDistance> distances;
    try {
      const TransformRecord element = make_record(inputs.spec(), inputs.canvas(), g);
      action::FrameMap map = action::frame_map_for(
          element, true, element_calibration ? &*element_calibration : nullptr);
      map.map_files = false;
      expected = m_schema.apply(base, map);
      // Maps are compared where both show content: the input's footprint on the canvas, and
      // wrapped, the canonical frames' footprints mapped back (not the fill of the warps).
      cv::Mat coverage;
      if (m_has_map) {
        coverage =
            action::map_coverage(element.to_canonical, element.input_size, element.canonical_size);
        if (!raw) {
          coverage &= action::map_coverage(element.to_canonical * base_record.from_canonical,
                                           base_record.canonical_size, element.canonical_size);
          coverage &= action::map_coverage(found_record.from_canonical, found_record.canonical_size,
                                           element.canonical_size);
        }
      }
      distances = m_schema.compare(found, expected,
                                   action::Comparison{exact, m_has_map ? &coverage : nullptr});
    } catch (const Error& e) {
      throw Error("comparing the actions for " + context + ": " + e.what());
    }
    bool failed = false;
    for (const auto& d : distances) {
      const double tolerance = tolerance_for(d.unit, options.tolerances, exact);
      failed = failed || !within(d.distance, tolerance);
      if (!counted)
        continue;
      FieldStatistics& stats = field(d);
      if (stats.add(d.distance, tolerance, {label, g})) {
        stats.set_worst_detail({{"expected", expected}, {"found", found}});
      }
    }
    if (counted)
      ++m_audit.cases;
    if (m_sheet) {
      const cv::Mat& element = inputs.element(g);
      const cv::Point2d centre((element.cols - 1) / 2.0, (element.rows - 1) / 2.0);
      SheetTile tile{element, describe_element(group, g), false, failed, {}};
      tile.marks = action_marks(m_schema, expected, kExpectedColour, true, centre);
      const auto found_marks = action_marks(m_schema, found, kFoundColour, false, centre);
      tile.marks.insert(tile.marks.end(), found_marks.begin(), found_marks.end());
      tiles.push_back(std::move(tile));
    }
  }
  return tiles;
}

void PolicyAuditor::add_image(const cv::Mat& image, const std::string& label) {
  const PolicyAuditOptions& options = m_audit.options;
  const Orbit orbit(image, options.spec);
  const bool exact = orbit_exact(options.spec, image.size());
  m_policy.forget();
  if (!m_sheet) {
    check_orbit(image, orbit, label, options.raw, true);
  } else {
    const int selected = canonicalize_orbit(orbit, m_scorer, options.tie_tolerance).record.element;
    for (const bool raw : {true, false}) {
      std::vector<SheetTile> tiles = check_orbit(image, orbit, label, raw, raw == options.raw);
      tiles.at(static_cast<std::size_t>(selected)).selected = true;
      m_sheet->add_row(label + (raw ? ": raw policy P(g.I)" : ": wrapped policy W(g.I)") +
                           (raw == options.raw ? "" : " (not under test)"),
                       tiles);
    }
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

PolicyAudit run_policy_audit(const InputSet& inputs, const PolicyAuditOptions& options,
                             const action::Schema& schema, Policy& policy, Scorer& scorer,
                             ContactSheet* sheet) {
  PolicyAuditor auditor(options, schema, policy, scorer);
  auditor.set_sheet(sheet);
  for_each_input(inputs, options.limits,
                 [&](const InputFrame& frame) { auditor.add_image(frame.image, frame.label); });
  return auditor.result();
}

}  // namespace eq::check
