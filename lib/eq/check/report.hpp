#pragma once
// The audits' reports: a table plus a summary line for people, or one JSON document. One
// source per audit (canon_report.cpp, policy_report.cpp, scorer_report.cpp, runs_report.cpp);
// what they share is in report_format.hpp.
//
// Text (stdout): a header line naming the check, one table row per image (canon) or per action
// field (policy), for canon the distribution of margins (margins.hpp: quantiles and a decade
// histogram) and the ambiguous images (I's margin, its tied elements, the elements g whose g . I
// is ambiguous), the failing cases (at most kMaxListedFailures), and a last line starting
// "verdict: " that says pass or fail in words. JSON (--json): one document on one line,
//   canon:  {"check":"canon","group":..,"scorer":..,"canvas":..,"image_tolerance":..,
//            "images":[{"image":..,"size":[W,H],"exact":..,"elements":..,"element":..,
//                       "invariance_failures":..,"consistency_failures":..,"ambiguous":..,
//                       "min_margin":..|null,"max_difference":..,"failures":[...],
//                       "margin":..|null,"input_ambiguous":..,"tied":[..],
//                       "ambiguous_elements":[..]}],
//            "margins":{"count":..,"quantiles":{"p0":..,"p5":..,"p25":..,"p50":..,"p75":..,
//                       "p95":..,"p100":..},"histogram":[{"low":..,"high":..|null,"count":..}]},
//            "ambiguous_images":[..],
//            "summary":{"images":..,"elements":..,"invariance_failures":..,
//                       "consistency_failures":..,"ambiguous":..},"pass":true|false}
//   policy: {"check":"policy","mode":"wrapped"|"raw","group":..,"scorer":..,"canvas":..,
//            "images":..,"cases":..,"policy_runs":..,"cache_hits":..,
//            "fields":[{"path":..,"type":..,"unit":..,"tolerance":..,"count":..,"max":..,
//                       "mean":..,"p95":..,"within":..,"beyond":..,
//                       "worst":{"image":..,"element":..,"expected":..,"found":..}}],
//            "violations":..,"pass":true|false}
//   scorer: {"check":"scorer","group":..,"scorer":..,"canvas":..,"disk_mask":..,"images":..,
//            "inexact_images":..,"tolerance":..,"elements":[{"element":g,"cases":..,
//            "beyond":..,"max_deviation":..,"worst":{"image":..,"j":..,"jg":..,"found":..,
//            "expected":..}|null}],"violations":..,"pass":..}
//   runs:   {"check":"runs","log":..,"group":..,"scorer":..,"canvas":..,"disk_mask":..,
//            "records":..,"ok":..,"wrong":..,"unreadable":..,"fields":[as policy],
//            "flagged":[{"line":..,"status":"wrong"|"unreadable","observation":..|null,
//                        "instruction":..,"element":..|null,"problems":[{"check":"action"|
//                        "transform"|"unreadable","message":..,"what":..,"found":..,
//                        "expected":..,"distance":..}]}],"status":0|1|2,"pass":..}
//   The runs report lists every flagged record (not only the first kMaxListedFailures); its
//   verdict line names the lines ("TROUBLE" when a record was unreadable, "FAIL" when one was
//   wrong).
// A field judged against two tolerances (exact and interpolated orbits) has "tolerance":
// [smallest, largest]. Numbers that are not finite are written as null in JSON ("inf" in text).

#include <iosfwd>
#include <nlohmann/json.hpp>

#include "eq/check/canon_audit.hpp"
#include "eq/check/policy_audit.hpp"
#include "eq/check/runs_audit.hpp"
#include "eq/check/scorer_audit.hpp"

namespace eq::check {

inline constexpr std::size_t kMaxListedFailures = 10;

void print_report(const CanonAudit& audit, std::ostream& out);
nlohmann::json to_json(const CanonAudit& audit);

void print_report(const PolicyAudit& audit, std::ostream& out);
nlohmann::json to_json(const PolicyAudit& audit);

// The "margins" member of the canon report (see above).
nlohmann::json margins_json(const std::vector<double>& margins, double tie_tolerance);

void print_report(const ScorerAudit& audit, std::ostream& out);
nlohmann::json to_json(const ScorerAudit& audit);

void print_report(const RunsAudit& audit, std::ostream& out);
nlohmann::json to_json(const RunsAudit& audit);

// "%.4g" of a number; "inf", "nan" as such; "-" for none.
std::string format_number(double value);

}  // namespace eq::check
