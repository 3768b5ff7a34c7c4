#include "eq/check/report_format.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "eq/check/pipeline.hpp"
#include "eq/check/report.hpp"

namespace eq::check {
namespace {

using nlohmann::json;

std::string tolerance_text(const FieldStatistics& f) {
  if (f.min_tolerance() == f.max_tolerance())
    return format_number(f.max_tolerance());
  return format_number(f.min_tolerance()) + ".." + format_number(f.max_tolerance());
}

}  // namespace

std::string shown_value(const std::string& dumped) {
  if (dumped.size() <= kShownValueChars)
    return dumped;
  std::size_t cut = kShownValueChars;
  while (cut > 0 && (static_cast<unsigned char>(dumped[cut]) & 0xC0) == 0x80)
    --cut;  // not inside a UTF-8 character
  return dumped.substr(0, cut) + "... (" + std::to_string(dumped.size()) +
         " characters; --json has it whole)";
}

void Table::print(std::ostream& out) const {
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

json number_json(double value) {
  return std::isfinite(value) ? json(value) : json(nullptr);
}

std::string plural(long n, const std::string& word) {
  return std::to_string(n) + " " + word + (n == 1 ? "" : "s");
}

std::string spec_summary(const OrbitSpec& spec, const std::string& scorer) {
  return spec.group.name() + ", scorer " + scorer + ", canvas " + to_string(spec.canvas) +
         (spec.disk_mask ? ", disk mask" : "") +
         (spec.translation != Translation::none ? ", translate " + to_string(spec.translation)
                                                : std::string());
}

std::string format_number(double value) {
  if (std::isnan(value))
    return "nan";
  if (std::isinf(value))
    return value > 0 ? "inf" : "-inf";
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", value);
  return text;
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
        << shown_value(field_value(detail.value("expected", nlohmann::ordered_json()), f.path()))
        << ", found "
        << shown_value(field_value(detail.value("found", nlohmann::ordered_json()), f.path()))
        << "\n";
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

}  // namespace eq::check
