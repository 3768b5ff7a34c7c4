#pragma once
// Summary statistics of one action field's distances over every case an audit checked.
//
// A case is one (input image, group element) pair. Each distance comes with the tolerance it was
// judged against (the default pixel tolerance differs between exact and inexact orbits, so one
// field may see two). A distance is within tolerance when distance <= tolerance; a NaN never is.
// The worst case is the first case with the largest distance (a NaN counts as infinitely far).
// Percentiles interpolate linearly between order statistics (numpy's default): the q-th
// percentile of sorted x[0..n-1] is x[h] + (h - floor h)(x[floor h + 1] - x[floor h]) at
// h = (n - 1) q / 100.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "eq/action/unit.hpp"

namespace eq::check {

// The q-th percentile (0 <= q <= 100) of `values`, see above; NaN for no values.
double percentile(std::vector<double> values, double q);

// Whether `distance` passes `tolerance`.
bool within(double distance, double tolerance);

// The value a distance's path (action::FieldDistance::path) names in `action`: a concrete
// pointer, possibly followed by a slice "[begin:end]" of an array's components. Null when the
// action has no such value.
nlohmann::json field_value(const nlohmann::ordered_json& action, const std::string& path);

struct CaseRef {
  std::string image;  // the input's label ("scene.png", "stream.pnm#2")
  int element = 0;    // the group element g
};

class FieldStatistics {
 public:
  // `part` is empty, or the part of the value measured ("position"; action::FieldDistance).
  FieldStatistics(std::string path, std::string part, std::string type, action::Unit unit);

  // Records one distance; returns true when it is the new worst case (so that the caller can
  // attach details with set_worst_detail).
  bool add(double distance, double tolerance, const CaseRef& where);
  void set_worst_detail(nlohmann::ordered_json detail) { m_worst_detail = std::move(detail); }

  const std::string& path() const { return m_path; }  // names the value (field_value)
  const std::string& part() const { return m_part; }
  std::string label() const { return m_part.empty() ? m_path : m_path + " (" + m_part + ")"; }
  const std::string& type() const { return m_type; }
  action::Unit unit() const { return m_unit; }
  int count() const { return static_cast<int>(m_distances.size()); }
  int beyond() const { return m_beyond; }  // cases beyond tolerance
  double max() const;                      // NaN for no cases; +inf when a NaN was seen
  double mean() const;
  double p95() const { return percentile(m_distances, 95.0); }
  double fraction_within() const;  // 1 for no cases
  double min_tolerance() const { return m_min_tolerance; }
  double max_tolerance() const { return m_max_tolerance; }
  const std::optional<CaseRef>& worst() const { return m_worst; }
  const nlohmann::ordered_json& worst_detail() const { return m_worst_detail; }

 private:
  std::string m_path;
  std::string m_part;
  std::string m_type;
  action::Unit m_unit;
  std::vector<double> m_distances;
  int m_beyond = 0;
  double m_worst_distance = -1.0;
  std::optional<CaseRef> m_worst;
  nlohmann::ordered_json m_worst_detail;
  double m_min_tolerance = 0.0;
  double m_max_tolerance = 0.0;
};

}  // namespace eq::check
