#include "eq/check/report.hpp"

#include <cmath>
#include <cstdio>
#include <ostream>
#include <sstream>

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
      out << line << "\n";
    }
  }

 private:
  std::vector<std::vector<std::string>> m_rows;
};

std::string spec_summary(const OrbitSpec& spec, const std::string& scorer) {
  return spec.group.name() + ", scorer " + scorer + ", canvas " + to_string(spec.canvas) +
         (spec.disk_mask ? ", disk mask" : "");
}

// The value a distance's path names in `action`: a concrete pointer, possibly followed by a
// slice "[begin:end]" of an array's components. Null when the action has no such value.
json field_value(const nlohmann::ordered_json& action, const std::string& path) {
  std::string pointer_text = path;
  std::size_t begin = 0, end = 0;
  bool sliced = false;
  if (const auto open = path.rfind('['); open != std::string::npos && path.back() == ']') {
    sliced = std::sscanf(path.c_str() + open, "[%zu:%zu]", &begin, &end) == 2;
    if (sliced)
      pointer_text = path.substr(0, open);
  }
  try {
    const nlohmann::ordered_json::json_pointer pointer(pointer_text);
    if (!action.contains(pointer))
      return nullptr;
    const nlohmann::ordered_json& value = action.at(pointer);
    if (!sliced || !value.is_array() || end > value.size() || begin >= end)
      return json(value);
    if (end - begin == 1)
      return json(value[begin]);
    json part = json::array();
    for (std::size_t i = begin; i < end; ++i)
      part.push_back(json(value[i]));
    return part;
  } catch (const nlohmann::json::exception&) {
    return nullptr;
  }
}

std::string tolerance_text(const FieldStatistics& f) {
  if (f.min_tolerance() == f.max_tolerance())
    return format_number(f.max_tolerance());
  return format_number(f.min_tolerance()) + ".." + format_number(f.max_tolerance());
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

void print_report(const CanonAudit& audit, std::ostream& out) {
  const OrbitSpec& spec = audit.options.spec;
  out << "eq-check canon: " << spec_summary(spec, audit.scorer_name) << "\n";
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
  std::size_t listed = 0;
  for (const auto& r : audit.images) {
    for (const auto& f : r.failures) {
      if (listed++ == kMaxListedFailures)
        out << "...\n";
      if (listed > kMaxListedFailures)
        continue;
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
    out << "pass: " << plural(static_cast<long>(audit.images.size()), "image") << ", "
        << plural(elements, "element") << ", canonicalization invariant and consistent";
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
  long elements = 0, invariance = 0, consistency = 0, ambiguous = 0;
  for (const auto& r : audit.images) {
    json failures = json::array();
    for (const auto& f : r.failures) {
      json j = {{"element", f.element}, {"property", f.property}};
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
                      {"element", r.element},
                      {"invariance_failures", r.invariance_failures},
                      {"consistency_failures", r.consistency_failures},
                      {"ambiguous", r.ambiguous},
                      {"min_margin", r.min_margin ? json(*r.min_margin) : json(nullptr)},
                      {"max_difference", number_json(r.max_difference)},
                      {"failures", failures}});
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
          {"image_tolerance", audit.options.image_tolerance},
          {"images", images},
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
  Table table;
  table.row({"field", "type", "unit", "tolerance", "max", "mean", "p95", "within", "worst case"});
  long distances = 0;
  for (const auto& f : audit.fields) {
    char within[16];
    std::snprintf(within, sizeof within, "%.1f%%", 100.0 * f.fraction_within());
    table.row({f.path(), f.type(), f.unit().empty() ? "-" : f.unit(), tolerance_text(f),
               format_number(f.max()), format_number(f.mean()), format_number(f.p95()), within,
               f.worst() && f.max() > 0
                   ? f.worst()->image + ", element " +
                         describe_element(options.spec.group, f.worst()->element)
                   : "-"});
    distances += f.count();
  }
  table.print(out);
  for (const auto& f : audit.fields) {
    if (f.beyond() == 0 || !f.worst())
      continue;
    const nlohmann::ordered_json& detail = f.worst_detail();
    out << "worst " << f.path() << ": " << f.worst()->image << ", element "
        << describe_element(options.spec.group, f.worst()->element) << ": expected "
        << field_value(detail.value("expected", nlohmann::ordered_json()), f.path()).dump()
        << ", found "
        << field_value(detail.value("found", nlohmann::ordered_json()), f.path()).dump() << "\n";
  }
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
  json fields = json::array();
  for (const auto& f : audit.fields) {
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
    fields.push_back({{"path", f.path()},
                      {"type", f.type()},
                      {"unit", f.unit()},
                      {"tolerance", f.min_tolerance() == f.max_tolerance()
                                        ? json(f.max_tolerance())
                                        : json::array({f.min_tolerance(), f.max_tolerance()})},
                      {"count", f.count()},
                      {"max", number_json(f.max())},
                      {"mean", number_json(f.mean())},
                      {"p95", number_json(f.p95())},
                      {"within", f.fraction_within()},
                      {"beyond", f.beyond()},
                      {"worst", worst}});
  }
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
