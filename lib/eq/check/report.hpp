#pragma once
// The audits' reports: a table plus a summary line for people, or one JSON document.
//
// Text (stdout): a header line naming the check, one table row per image (canon) or per action
// field (policy), the failing cases (at most kMaxListedFailures), and a last line starting
// "verdict: " that says pass or fail in words. JSON (--json): one document on one line,
//   canon:  {"check":"canon","group":..,"scorer":..,"canvas":..,"image_tolerance":..,
//            "images":[{"image":..,"size":[W,H],"exact":..,"elements":..,"element":..,
//                       "invariance_failures":..,"consistency_failures":..,"ambiguous":..,
//                       "min_margin":..|null,"max_difference":..,"failures":[...]}],
//            "summary":{"images":..,"elements":..,"invariance_failures":..,
//                       "consistency_failures":..,"ambiguous":..},"pass":true|false}
//   policy: {"check":"policy","mode":"wrapped"|"raw","group":..,"scorer":..,"canvas":..,
//            "images":..,"cases":..,"policy_runs":..,"cache_hits":..,
//            "fields":[{"path":..,"type":..,"unit":..,"tolerance":..,"count":..,"max":..,
//                       "mean":..,"p95":..,"within":..,"beyond":..,
//                       "worst":{"image":..,"element":..,"expected":..,"found":..}}],
//            "violations":..,"pass":true|false}
// A field judged against two tolerances (exact and interpolated orbits) has "tolerance":
// [smallest, largest]. Numbers that are not finite are written as null in JSON ("inf" in text).

#include <iosfwd>
#include <nlohmann/json.hpp>

#include "eq/check/canon_audit.hpp"
#include "eq/check/policy_audit.hpp"

namespace eq::check {

inline constexpr std::size_t kMaxListedFailures = 10;

void print_report(const CanonAudit& audit, std::ostream& out);
nlohmann::json to_json(const CanonAudit& audit);

void print_report(const PolicyAudit& audit, std::ostream& out);
nlohmann::json to_json(const PolicyAudit& audit);

// "%.4g" of a number; "inf", "nan" as such; "-" for none.
std::string format_number(double value);

}  // namespace eq::check
