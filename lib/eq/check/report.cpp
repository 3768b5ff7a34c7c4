#include "eq/check/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <sstream>

#include "eq/check/margins.hpp"
#include "eq/check/pipeline.hpp"

namespace eq::check {
namespace {

using nlohmann::json;

json number_json(double value) {
  return std::isfinite(value) ? json(value) : json(nullptr);
}

std::string plural(long n, const std::string& word) {
  return std::to_string(n) + " " + word + (n == 1 ? "" : "s");
}

// A table whose columns are as wide as their widest cell, separated by two spaces.
class Table {
 public:
  void row(std::vector<std::string> cells) { m_rows.push_back(std::move(cells)); }
  void print(std::ostream& out) const {
    std::vector<std::size_t> width;
    for (const auto& r : m_rows) {
      width.resize(std::max(width.size(), r.size()));
      for (std::size_t c = 0; c < r.size(); ++c)
        width[c] = std::max(width[c], r[c].size());
    }
    for (const auto& r : m_rows) {
      std::string line;
      for (std::size_t c = 0; c < r.size(); ++c) {
        line += r[c];
        if (c + 1 < r.size())
          line += std::string(width[c] - r[c].size() + 2, ' ');
      }
      line.erase(line.find_last_not_of(' ') + 1);
      out << line << "\n";
    }
  }

 private:
  std::vector<std::vector<std::string>> m_rows;
};

std::string spec_summary(const OrbitSpec& spec, const std::string& scorer) {
  return spec.group.name() + ", scorer " + scorer + ", canvas " + to_string(spec.canvas) +
         (spec.disk_mask ? ", disk mask" : "") +
         (spec.translation != Translation::none ? ", translate " + to_string(spec.translation)
                                                : std::string());
}

std::string tolerance_text(const FieldStatistics& f) {
  if (f.min_tolerance() == f.max_tolerance())
    return format_number(f.max_tolerance());
  return format_number(f.min_tolerance()) + ".." + format_number(f.max_tolerance());
}

// What the turned copies g . I of an audit were: canon_audit.hpp.
std::string canon_copies(const OrbitSpec& spec) {
  return spec.translation != Translation::none ? "input" : "canvas";
}

std::vector<double> all_margins(const CanonAudit& audit) {
  std::vector<double> margins;
  for (const auto& r : audit.images)
    margins.insert(margins.end(), r.margins.begin(), r.margins.end());
  return margins;
}

std::string join(const std::vector<int>& values) {
  std::string text;
  for (int v : values)
    text += (text.empty() ? "" : " ") + std::to_string(v);
  return text;
}

bool listed_ambiguous(const CanonImageResult& r) {
  return r.input_ambiguous || !r.ambiguous_elements.empty();
}

std::string bin_label(const MarginBin& bin, bool first) {
  if (first)
    return "<= " + format_number(bin.high) + " (tie)";
  return "(" + format_number(bin.low) + ", " + format_number(bin.high) + "]";
}

void print_margins(const CanonAudit& audit, std::ostream& out) {
  const MarginDistribution d = margin_distribution(all_margins(audit), audit.options.tie_tolerance);
  if (d.count == 0)
    return;
  out << "margins over " << plural(d.count, "record") << ":";
  for (const auto& [q, value] : d.quantiles) {
    const std::string name = q == 0     ? "min"
                             : q == 50  ? "median"
                             : q == 100 ? "max"
                                        : "p" + std::to_string(q);
    out << "  " << name << " " << format_number(value);
  }
  out << "\n";
  long most = 1;
  for (const MarginBin& bin : d.bins)
    most = std::max(most, bin.count);
  Table table;
  for (std::size_t i = 0; i < d.bins.size(); ++i) {
    const MarginBin& bin = d.bins[i];
    const auto bar = static_cast<std::size_t>((40 * bin.count + most - 1) / most);
    table.row({"  " + bin_label(bin, i == 0), std::to_string(bin.count), std::string(bar, '#')});
  }
  table.print(out);
}

void print_ambiguous(const CanonAudit& audit, std::ostream& out) {
  std::size_t listed = 0;
  for (const auto& r : audit.images) {
    if (!listed_ambiguous(r))
      continue;
    if (listed++ == kMaxListedFailures) {
      out << "...\n";
      break;
    }
    out << "ambiguous: " << r.image << ": margin "
        << (r.margin ? format_number(*r.margin) : std::string("-"));
    if (r.tied.size() > 1)
      out << ", elements " << join(r.tied) << " tied";
    if (!r.ambiguous_elements.empty())
      out << ", ambiguous when turned by " << join(r.ambiguous_elements);
    out << "\n";
  }
}

// The table of action fields (policy and runs audits), then each failing field's worst case;
// returns the number of distances.
long print_fields(const std::vector<FieldStatistics>& fields, const Group& group,
                  std::ostream& out) {
  Table table;
  table.row({"field", "type", "unit", "tolerance", "max", "mean", "p95", "within", "worst case"});
  long distances = 0;
  for (const auto& f : fields) {
    char within[16];
    std::snprintf(within, sizeof within, "%.1f%%", 100.0 * f.fraction_within());
    const std::string unit = action::unit_symbol(f.unit());
    table.row({f.label(), f.type(), unit.empty() ? "-" : unit, tolerance_text(f),
               format_number(f.max()), format_number(f.mean()), format_number(f.p95()), within,
               f.worst() && f.max() > 0
                   ? f.worst()->image + ", element " + describe_element(group, f.worst()->element)
                   : "-"});
    distances += f.count();
  }
  table.print(out);
  for (const auto& f : fields) {
    if (f.beyond() == 0 || !f.worst())
      continue;
    const nlohmann::ordered_json& detail = f.worst_detail();
    out << "worst " << f.label() << ": " << f.worst()->image << ", element "
        << describe_element(group, f.worst()->element) << ": expected "
        << field_value(detail.value("expected", nlohmann::ordered_json()), f.path()).dump()
        << ", found "
        << field_value(detail.value("found", nlohmann::ordered_json()), f.path()).dump() << "\n";
  }
  return distances;
}

json fields_json(const std::vector<FieldStatistics>& statistics) {
  json fields = json::array();
  for (const auto& f : statistics) {
    json worst = nullptr;
    if (f.worst()) {
      const nlohmann::ordered_json& detail = f.worst_detail();
      worst = {
          {"image", f.worst()->image},
          {"element", f.worst()->element},
          {"distance", number_json(f.max())},
          {"expected", field_value(detail.value("expected", nlohmann::ordered_json()), f.path())},
          {"found", field_value(detail.value("found", nlohmann::ordered_json()), f.path())}};
    }
    json entry = {{"path", f.path()},
                  {"type", f.type()},
                  {"unit", action::unit_symbol(f.unit())},
                  {"tolerance", f.min_tolerance() == f.max_tolerance()
                                    ? json(f.max_tolerance())
                                    : json::array({f.min_tolerance(), f.max_tolerance()})},
                  {"count", f.count()},
                  {"max", number_json(f.max())},
                  {"mean", number_json(f.mean())},
                  {"p95", number_json(f.p95())},
                  {"within", f.fraction_within()},
                  {"beyond", f.beyond()},
                  {"worst", worst}};
    if (!f.part().empty())
      entry["part"] = f.part();
    fields.push_back(std::move(entry));
  }
  return fields;
}

}  // namespace

std::string format_number(double value) {
  if (std::isnan(value))
    return "nan";
  if (std::isinf(value))
    return value > 0 ? "inf" : "-inf";
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", value);
  return text;
}

json margins_json(const std::vector<double>& margins, double tie_tolerance) {
  const MarginDistribution d = margin_distribution(margins, tie_tolerance);
  json quantiles = json::object();
  for (const auto& [q, value] : d.quantiles)
    quantiles["p" + std::to_string(q)] = number_json(value);
  json histogram = json::array();
  for (const MarginBin& bin : d.bins)
    histogram.push_back({{"low", bin.low}, {"high", number_json(bin.high)}, {"count", bin.count}});
  return {{"count", d.count}, {"quantiles", quantiles}, {"histogram", histogram}};
}

void print_report(const CanonAudit& audit, std::ostream& out) {
  const OrbitSpec& spec = audit.options.spec;
  out << "eq-check canon: " << spec_summary(spec, audit.scorer_name) << "\n";
  if (canon_copies(spec) == "canvas") {
    out << "g . I: the canvas of I turned by g (not I turned before placement)\n";
  } else {
    out << "g . I: the whole input I turned by g (not its centred canvas)\n";
  }
  Table table;
  table.row({"image", "size", "elements", "invariance", "consistency", "ambiguous", "min-margin",
             "max-diff"});
  long elements = 0, invariance = 0, consistency = 0, ambiguous = 0;
  bool any_inexact = false;
  for (const auto& r : audit.images) {
    table.row({r.image, std::to_string(r.size.width) + "x" + std::to_string(r.size.height),
               std::to_string(r.elements), std::to_string(r.invariance_failures),
               std::to_string(r.consistency_failures), std::to_string(r.ambiguous),
               r.min_margin ? format_number(*r.min_margin) : "-",
               format_number(r.max_difference) + (r.exact ? "" : "*")});
    elements += r.elements;
    invariance += r.invariance_failures;
    consistency += r.consistency_failures;
    ambiguous += r.ambiguous;
    any_inexact = any_inexact || !r.exact;
  }
  table.print(out);
  if (any_inexact) {
    out << "* interpolated orbit: canonical images may differ by a mean of "
        << format_number(audit.options.image_tolerance) << " per sample\n";
  }
  print_margins(audit, out);
  print_ambiguous(audit, out);
  std::size_t listed = 0;
  for (const auto& r : audit.images) {
    for (const auto& f : r.failures) {
      if (listed++ == kMaxListedFailures)
        out << "...\n";
      if (listed > kMaxListedFailures)
        continue;
      if (f.element < 0) {
        const std::string moved =
            "moved by (" + std::to_string(f.shift.x) + ", " + std::to_string(f.shift.y) + ")";
        if (f.property == "invariance") {
          out << r.image << ", " << moved << ": canon(shift_d F) differs from canon(F) (mean "
              << "absolute difference " << format_number(f.difference) << ")\n";
        } else {
          out << r.image << ", " << moved << ": to_canonical(shift_d F) * d is not "
              << "to_canonical(F) (elements " << f.found_g_est << " and " << f.expected_g_est
              << ")\n";
        }
        continue;
      }
      const std::string element = describe_element(spec.group, f.element);
      if (f.property == "invariance") {
        out << r.image << ", element " << element
            << ": canon(g.I) differs from canon(I) (mean absolute difference "
            << format_number(f.difference) << ")\n";
      } else {
        out << r.image << ", element " << element << ": g_est(g.I) is " << f.found_g_est
            << ", but g * g_est(I) is " << f.expected_g_est << "\n";
      }
    }
  }
  out << "verdict: ";
  if (invariance + consistency == 0) {
    long shifts = 0;
    for (const auto& r : audit.images)
      shifts += r.shifts;
    out << "pass: " << plural(static_cast<long>(audit.images.size()), "image") << ", "
        << plural(elements, "element")
        << (shifts > 0 ? ", " + plural(shifts, "shift") : std::string())
        << ", canonicalization invariant and consistent";
  } else {
    out << "FAIL: " << plural(invariance, "invariance failure") << ", "
        << plural(consistency, "consistency failure") << " in " << plural(elements, "element");
  }
  if (ambiguous > 0)
    out << " (" << ambiguous << " ambiguous, consistency not checked)";
  out << "\n";
}

json to_json(const CanonAudit& audit) {
  const OrbitSpec& spec = audit.options.spec;
  json images = json::array();
  json ambiguous_images = json::array();
  long elements = 0, invariance = 0, consistency = 0, ambiguous = 0;
  for (const auto& r : audit.images) {
    json failures = json::array();
    for (const auto& f : r.failures) {
      json j = {{"element", f.element}, {"property", f.property}};
      if (f.element < 0)
        j["shift"] = {f.shift.x, f.shift.y};
      if (f.property == "invariance") {
        j["difference"] = number_json(f.difference);
      } else {
        j["expected_g_est"] = f.expected_g_est;
        j["found_g_est"] = f.found_g_est;
      }
      failures.push_back(j);
    }
    images.push_back({{"image", r.image},
                      {"size", {r.size.width, r.size.height}},
                      {"exact", r.exact},
                      {"elements", r.elements},
                      {"shifts", r.shifts},
                      {"element", r.element},
                      {"invariance_failures", r.invariance_failures},
                      {"consistency_failures", r.consistency_failures},
                      {"ambiguous", r.ambiguous},
                      {"min_margin", r.min_margin ? json(*r.min_margin) : json(nullptr)},
                      {"max_difference", number_json(r.max_difference)},
                      {"failures", failures},
                      {"margin", r.margin ? json(*r.margin) : json(nullptr)},
                      {"input_ambiguous", r.input_ambiguous},
                      {"tied", r.tied},
                      {"ambiguous_elements", r.ambiguous_elements}});
    if (listed_ambiguous(r))
      ambiguous_images.push_back(r.image);
    elements += r.elements;
    invariance += r.invariance_failures;
    consistency += r.consistency_failures;
    ambiguous += r.ambiguous;
  }
  return {{"check", "canon"},
          {"group", spec.group.name()},
          {"scorer", audit.scorer_name},
          {"canvas", to_string(spec.canvas)},
          {"disk_mask", spec.disk_mask},
          {"translation", to_string(spec.translation)},
          {"copies", canon_copies(spec)},
          {"image_tolerance", audit.options.image_tolerance},
          {"images", images},
          {"margins", margins_json(all_margins(audit), audit.options.tie_tolerance)},
          {"ambiguous_images", ambiguous_images},
          {"summary",
           {{"images", audit.images.size()},
            {"elements", elements},
            {"invariance_failures", invariance},
            {"consistency_failures", consistency},
            {"ambiguous", ambiguous}}},
          {"pass", audit.violations() == 0}};
}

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

namespace eq::check {
namespace {

std::string tolerance_range(double low, double high) {
  return low == high ? format_number(high) : format_number(low) + ".." + format_number(high);
}

json range_json(double low, double high) {
  return low == high ? json(high) : json::array({low, high});
}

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
        out << "action " << p.what << ": executed " << p.found.dump() << ", but the canonical "
            << "action mapped back is " << p.expected.dump() << " (distance "
            << format_number(p.distance) << ")\n";
      } else {
        out << "transform " << p.what << ": recorded " << p.found.dump()
            << ", but re-canonicalizing gives " << p.expected.dump() << "\n";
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
