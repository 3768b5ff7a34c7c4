#pragma once
// The recorded-run audit (eq-check runs): were the actions a wrapped policy executed the ones
// canonicalization says it should have executed?
//
// A run log is JSON Lines, one object per step (man eq-check(1), "RUN LOGS"):
//   {"observation": "obs/0001.png",             the image the policy wrapper saw (a path)
//    "transform": {...} | "t/0001.json",        eq-canon's transform record (record.hpp), inline
//                                               or a file holding one ("eq" is read when there
//                                               is no "transform", as record streams name it)
//    "canonical_action": {...},                 what the policy answered on the canonical image
//    "executed_action": {...},                  what was sent to the robot, in the observation's
//                                               pixel frame
//    "instruction": "...",                      optional, reported
//    "executed_float32": ["/actions"]}          optional: JSON Pointers into executed_action of
//                                               the values sent in single precision (eq-serve
//                                               logs them): the mapped canonical values there are
//                                               rounded to float32 before they are compared
// Other members are ignored. Relative paths are taken against --root, else the log's folder
// (inputs.hpp, resolve_record_path). Each record gets two checks:
//   action     executed == rho(record) canonical: the canonical action mapped through the
//              recorded from_canonical (schema.apply), compared field by field with
//              schema.compare and judged by tolerance_for (verdict.hpp; exact per the record);
//   transform  re-canonicalizing the observation with the audit's orbit and scorer options
//              gives the recorded transform: the same group, element, input and canonical size,
//              and to_canonical and from_canonical within kMatrixTolerance entry by entry.
// A record is ok when both hold, wrong when either does (every mismatch is listed, with the
// values), and unreadable when it cannot be checked at all: a line that is not JSON, not an
// object, a member missing or of the wrong type, an observation that cannot be read, a
// transform record record_from_json rejects, an action without a schema field. The audit
// carries on past every record. Its status: 2 when any record was unreadable (trouble wins),
// else 1 when any was wrong, else 0.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "eq/action/schema.hpp"
#include "eq/check/statistics.hpp"
#include "eq/check/verdict.hpp"
#include "eq/exit_status.hpp"
#include "eq/io/frame.hpp"
#include "eq/orbit.hpp"
#include "eq/score/scorer.hpp"

namespace eq::check {

inline constexpr double kMatrixTolerance = 1e-9;

struct RunsAuditOptions {
  OrbitSpec spec;
  double tie_tolerance = 1e-9;
  Tolerances tolerances;
  io::Limits limits;
  std::string root;  // folder for relative paths, or empty: the log's folder
};

// One thing wrong with one record.
struct RunProblem {
  std::string check;  // "action", "transform" or "unreadable"
  std::string what;   // action: the field ("/pick"); transform: the key ("element")
  std::string message;
  nlohmann::json found = nullptr;     // executed value / recorded value
  nlohmann::json expected = nullptr;  // mapped canonical value / recomputed value
  double distance = 0.0;              // action: the field's distance; transform: entry difference
};

struct RunRecord {
  enum class Status { ok, wrong, unreadable };
  long line = 0;
  Status status = Status::ok;
  std::string observation;  // as the record writes it
  std::string instruction;
  int element = -1;  // the recorded element, -1 when unknown
  std::vector<RunProblem> problems;
};

struct RunsAudit {
  RunsAuditOptions options;
  std::string log;  // "'runs.jsonl'" or "standard input"
  std::string scorer_name;
  long records = 0;
  long ok = 0;
  std::vector<RunRecord> flagged;       // wrong and unreadable records, in log order
  std::vector<FieldStatistics> fields;  // action distances over every checked record

  long wrong() const;
  long unreadable() const;
  // See above: 2, 1 or 0.
  ExitStatus status() const;
};

// Audits the log at `path` ("-" = stdin). Throws eq::Error only when the log cannot be opened
// or read; every record's trouble is a RunRecord. `schema` must not be empty.
RunsAudit run_runs_audit(const std::string& path, const RunsAuditOptions& options,
                         const action::Schema& schema, Scorer& scorer);

}  // namespace eq::check
