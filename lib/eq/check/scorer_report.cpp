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

std::string tolerance_range(double low, double high) {
  return low == high ? format_number(high) : format_number(low) + ".." + format_number(high);
}

json range_json(double low, double high) {
  return low == high ? json(high) : json::array({low, high});
}

}  // namespace

void print_report(const ScorerAudit& audit, std::ostream& out) {
  const ScorerAuditOptions& options = audit.options;
  const Group& group = options.spec.group;
  out << "eq-check scorer: " << spec_summary(options.spec, audit.scorer_name) << ": "
      << plural(audit.images, "image") << ", tolerance "
      << tolerance_range(audit.min_tolerance, audit.max_tolerance) << "\n";
  Table table;
  table.row({"element", "cases", "beyond", "max-deviation", "worst case"});
  long cases = 0;
  for (const auto& e : audit.elements) {
    table.row(
        {describe_element(group, e.element), std::to_string(e.cases), std::to_string(e.beyond),
         format_number(e.max_deviation),
         e.worst_image.empty() ? "-" : e.worst_image + ", j = " + std::to_string(e.worst_index)});
    cases += e.cases;
  }
  table.print(out);
  for (const auto& e : audit.elements) {
    if (e.beyond == 0)
      continue;
    const int k = permuted_index(group, e.element, e.worst_index);
    out << "worst g = " << describe_element(group, e.element) << ": " << e.worst_image << ": s_"
        << e.worst_index << "(g.I) = " << format_number(e.found) << ", but s_" << k
        << "(I) = " << format_number(e.expected) << "\n";
  }
  out << "verdict: ";
  if (audit.violations() == 0) {
    out << "pass: equivariant, s_j(g.I) == s_jg(I) within tolerance in all "
        << plural(cases, "case") << "\n";
  } else {
    out << "FAIL: not equivariant, s_j(g.I) == s_jg(I) violated in " << audit.violations() << " of "
        << plural(cases, "case") << "\n";
  }
}

json to_json(const ScorerAudit& audit) {
  const ScorerAuditOptions& options = audit.options;
  json elements = json::array();
  for (const auto& e : audit.elements) {
    json worst = nullptr;
    if (!e.worst_image.empty()) {
      worst = {{"image", e.worst_image},
               {"j", e.worst_index},
               {"jg", permuted_index(options.spec.group, e.element, e.worst_index)},
               {"found", number_json(e.found)},
               {"expected", number_json(e.expected)}};
    }
    elements.push_back({{"element", e.element},
                        {"cases", e.cases},
                        {"beyond", e.beyond},
                        {"max_deviation", number_json(e.max_deviation)},
                        {"worst", worst}});
  }
  return {{"check", "scorer"},
          {"group", options.spec.group.name()},
          {"scorer", audit.scorer_name},
          {"canvas", to_string(options.spec.canvas)},
          {"disk_mask", options.spec.disk_mask},
          {"images", audit.images},
          {"inexact_images", audit.inexact_images},
          {"tolerance", range_json(audit.min_tolerance, audit.max_tolerance)},
          {"elements", elements},
          {"violations", audit.violations()},
          {"pass", audit.violations() == 0}};
}

}  // namespace eq::check
