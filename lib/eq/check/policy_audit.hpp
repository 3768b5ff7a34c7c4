#pragma once
// The policy audit (eq-check policy): conventions section 4, property 3.
//
// A(J) is an action for image J, in J's pixel frame. For every input image I and every element
// g of the group, with g . I drawn by the library's Orbit and rho(g) the map of actions from I's
// frame to g . I's frame (schema.apply through the frame map of the element's record: pixels by
// its to_element; with the schema's calibration, world fields turned about the world point
// under the canvas centre, g . I being a picture of the canvas's world), the audit checks
//   wrapped (default)  W(g . I) == rho(g) W(I), where W(J) = uncanon(P(canon(J)), record(J)):
//                      J is canonicalized in process (pipeline.hpp), the policy P is run on the
//                      canonical image and its action is mapped back with the record's
//                      from_canonical. This is what eq-canon | policy | eq-uncanon computes.
//   raw                P(g . I) == rho(g) P(I): the policy itself, without canonicalization.
// P(I) is run on I as given; P(g . I) on the canvas-sized turned copy. Distances per field come
// from schema.compare(found, expected), each in its unit, and are judged as verdict.hpp says
// (world tolerances scaled by the calibration's pixel size).
//
// With a contact sheet (set_sheet), every image adds two rows to it, the raw policy's and the
// wrapped policy's (so the mode not under test is run too, for the picture only: its distances
// are not counted): each element g . I with the action found on it (dots and arrows, red) and
// the action expected there (rings and thin arrows, white), outlined in red when a field is
// beyond tolerance, and the canonical element of I outlined in green.

#include <map>
#include <string>
#include <vector>

#include "eq/action/schema.hpp"
#include "eq/canon.hpp"
#include "eq/check/contact_sheet.hpp"
#include "eq/check/inputs.hpp"
#include "eq/check/policy.hpp"
#include "eq/check/statistics.hpp"
#include "eq/check/verdict.hpp"
#include "eq/orbit.hpp"
#include "eq/score/scorer.hpp"

namespace eq::check {

struct PolicyAuditOptions {
  OrbitSpec spec;
  double tie_tolerance = kDefaultTieTolerance;
  bool raw = false;
  Tolerances tolerances;
  io::Limits limits;
};

struct PolicyAudit {
  PolicyAuditOptions options;
  std::string scorer_name;
  int images = 0;
  int cases = 0;           // images x group order
  int inexact_images = 0;  // images whose orbit interpolates
  int policy_runs = 0;
  int cache_hits = 0;
  std::vector<FieldStatistics> fields;  // in order of first appearance

  long violations() const;  // distances beyond tolerance, over all fields
};

class PolicyAuditor {
 public:
  // `schema`, `policy` and `scorer` must outlive the auditor.
  PolicyAuditor(PolicyAuditOptions options, const action::Schema& schema, Policy& policy,
                Scorer& scorer);

  // Checks every element of one image's orbit; throws eq::Error (a policy failure, an action
  // without a schema field) naming the image and the element.
  void add_image(const cv::Mat& image, const std::string& label);
  // The audit so far.
  PolicyAudit result() const;
  // Draws every image added from now on into `sheet` (see above); it must outlive the auditor.
  void set_sheet(ContactSheet* sheet) { m_sheet = sheet; }

 private:
  // P(image) (raw), or W(image): the canonical action mapped back with the calibration of
  // `image`'s frame (null when the schema has none).
  // `canonical_record`, when given, receives W's transform record (not with `raw`).
  nlohmann::ordered_json action_for(const cv::Mat& image, const OrbitSpec& spec,
                                    const std::string& context, bool raw,
                                    const action::Calibration* calibration,
                                    TransformRecord* canonical_record = nullptr);
  // Checks (and with `counted`, records) every element of the orbit in one mode; returns the
  // row of the contact sheet.
  std::vector<SheetTile> check_orbit(const cv::Mat& image, const Orbit& orbit,
                                     const std::string& label, bool raw, bool counted);
  FieldStatistics& field(const action::FieldDistance& distance);

  bool m_has_map = false;  // the schema has a map field: coverage is computed for it
  PolicyAudit m_audit;
  const action::Schema& m_schema;
  Policy& m_policy;
  Scorer& m_scorer;
  std::map<std::string, std::size_t> m_field_index;
  ContactSheet* m_sheet = nullptr;
};

// Audits every input image (inputs.hpp), drawing them into `sheet` when it is given.
PolicyAudit run_policy_audit(const InputSet& inputs, const PolicyAuditOptions& options,
                             const action::Schema& schema, Policy& policy, Scorer& scorer,
                             ContactSheet* sheet = nullptr);

}  // namespace eq::check
