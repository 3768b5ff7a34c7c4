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

std::string status_name(RunRecord::Status status) {
  switch (status) {
    case RunRecord::Status::ok:
      return "ok";
    case RunRecord::Status::wrong:
      return "wrong";
    default:
      return "unreadable";
  }
}

std::string lines_of(const RunsAudit& audit, RunRecord::Status status) {
  std::string text;
  std::size_t n = 0;
  for (const auto& r : audit.flagged) {
    if (r.status != status)
      continue;
    if (++n > kMaxListedFailures) {
      text += ", ...";
      break;
    }
    text += (text.empty() ? "" : ", ") + std::to_string(r.line);
  }
  return text;
}

}  // namespace

void print_report(const RunsAudit& audit, std::ostream& out) {
  const RunsAuditOptions& options = audit.options;
  out << "eq-check runs: " << audit.log << ", " << spec_summary(options.spec, audit.scorer_name)
      << ": " << plural(audit.records, "record") << ", " << audit.ok << " ok, " << audit.wrong()
      << " wrong, " << audit.unreadable() << " unreadable\n";
  print_fields(audit.fields, options.spec.group, out);
  for (const auto& r : audit.flagged) {
    const std::string head = "line " + std::to_string(r.line) +
                             (r.observation.empty() ? "" : " (" + r.observation + ")") + ": ";
    for (const auto& p : r.problems) {
      out << head;
      if (p.check == "unreadable") {
        out << "unreadable: " << p.message << "\n";
      } else if (p.check == "action") {
        out << "action " << p.what << ": executed " << shown_value(p.found)
            << ", but the canonical action mapped back is " << shown_value(p.expected)
            << " (distance " << format_number(p.distance) << ")\n";
      } else {
        out << "transform " << p.what << ": recorded " << shown_value(p.found)
            << ", but re-canonicalizing gives " << shown_value(p.expected) << "\n";
      }
    }
  }
  out << "verdict: ";
  const long wrong = audit.wrong(), unreadable = audit.unreadable();
  if (unreadable > 0) {
    out << "TROUBLE: " << unreadable << " of " << plural(audit.records, "record")
        << " unreadable (line" << (unreadable == 1 ? " " : "s ")
        << lines_of(audit, RunRecord::Status::unreadable) << ")";
    if (wrong > 0) {
      out << ", " << wrong << " wrong (line" << (wrong == 1 ? " " : "s ")
          << lines_of(audit, RunRecord::Status::wrong) << ")";
    }
  } else if (wrong > 0) {
    out << "FAIL: " << wrong << " of " << plural(audit.records, "record") << " wrong (line"
        << (wrong == 1 ? " " : "s ") << lines_of(audit, RunRecord::Status::wrong) << ")";
  } else {
    out << "pass: all " << plural(audit.records, "record")
        << " right: the executed action is the canonical one mapped back, and "
           "re-canonicalizing gives the recorded transform";
  }
  out << "\n";
}

json to_json(const RunsAudit& audit) {
  const RunsAuditOptions& options = audit.options;
  json flagged = json::array();
  for (const auto& r : audit.flagged) {
    json problems = json::array();
    for (const auto& p : r.problems) {
      json j = {{"check", p.check}, {"message", p.message}};
      if (p.check != "unreadable") {
        j["what"] = p.what;
        j["found"] = p.found;
        j["expected"] = p.expected;
        j["distance"] = number_json(p.distance);
      }
      problems.push_back(j);
    }
    flagged.push_back({{"line", r.line},
                       {"status", status_name(r.status)},
                       {"observation", r.observation.empty() ? json(nullptr) : json(r.observation)},
                       {"instruction", r.instruction},
                       {"element", r.element < 0 ? json(nullptr) : json(r.element)},
                       {"problems", problems}});
  }
  return {{"check", "runs"},
          {"log", audit.log},
          {"group", options.spec.group.name()},
          {"scorer", audit.scorer_name},
          {"canvas", to_string(options.spec.canvas)},
          {"disk_mask", options.spec.disk_mask},
          {"records", audit.records},
          {"ok", audit.ok},
          {"wrong", audit.wrong()},
          {"unreadable", audit.unreadable()},
          {"fields", fields_json(audit.fields)},
          {"flagged", flagged},
          {"status", static_cast<int>(audit.status())},
          {"pass", audit.status() == kExitSuccess}};
}

}  // namespace eq::check
