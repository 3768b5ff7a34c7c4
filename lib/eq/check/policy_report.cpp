#include "eq/check/report.hpp"

#include <algorithm>
#include <cstdio>
#include <ostream>

#include "eq/check/margins.hpp"
#include "eq/check/pipeline.hpp"
#include "eq/check/report_format.hpp"

namespace eq::check {
namespace {

using nlohmann::json;

}  // namespace

void print_report(const PolicyAudit& audit, std::ostream& out) {
  const PolicyAuditOptions& options = audit.options;
  out << "eq-check policy: " << (options.raw ? "the raw policy P" : "the wrapped policy W") << ", "
      << spec_summary(options.spec, audit.scorer_name) << ": " << plural(audit.images, "image")
      << ", " << plural(audit.cases, "case") << ", " << plural(audit.policy_runs, "policy run")
      << " (" << audit.cache_hits << " answered from memory)\n";
  const long distances = print_fields(audit.fields, options.spec.group, out);
  const std::string property = options.raw ? "P(g.I) == rho(g) P(I)" : "W(g.I) == rho(g) W(I)";
  out << "verdict: ";
  if (audit.violations() == 0) {
    out << "pass: equivariant, " << property << " within tolerance in all "
        << plural(distances, "distance") << "\n";
  } else {
    out << "FAIL: not equivariant, " << property << " violated in " << audit.violations() << " of "
        << plural(distances, "distance") << "\n";
  }
}

json to_json(const PolicyAudit& audit) {
  const PolicyAuditOptions& options = audit.options;
  const json fields = fields_json(audit.fields);
  return {{"check", "policy"},
          {"mode", options.raw ? "raw" : "wrapped"},
          {"group", options.spec.group.name()},
          {"scorer", audit.scorer_name},
          {"canvas", to_string(options.spec.canvas)},
          {"disk_mask", options.spec.disk_mask},
          {"images", audit.images},
          {"cases", audit.cases},
          {"policy_runs", audit.policy_runs},
          {"cache_hits", audit.cache_hits},
          {"fields", fields},
          {"violations", audit.violations()},
          {"pass", audit.violations() == 0}};
}

}  // namespace eq::check
