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

}  // namespace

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
  out << (spec.translation == Translation::none
              ? "g . I: the canvas of I turned by g (not I turned before placement)\n"
              : "g . I: the whole input I turned by g (not its centred canvas)\n");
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

}  // namespace eq::check
