#include "eq/check/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>

namespace eq::check {
namespace {

// NaNs sort as +inf, so that they are the worst and never hide among good values.
double comparable(double d) {
  return std::isnan(d) ? std::numeric_limits<double>::infinity() : d;
}

}  // namespace

double percentile(std::vector<double> values, double q) {
  if (values.empty())
    return std::numeric_limits<double>::quiet_NaN();
  for (double& v : values)
    v = comparable(v);
  std::sort(values.begin(), values.end());
  const double h = (static_cast<double>(values.size()) - 1.0) * std::clamp(q, 0.0, 100.0) / 100.0;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, values.size() - 1);
  if (values[lo] == values[hi])
    return values[lo];  // also keeps inf from becoming NaN
  return values[lo] + (h - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

bool within(double distance, double tolerance) {
  return distance <= tolerance;
}

FieldStatistics::FieldStatistics(std::string path, std::string part, std::string type,
                                 action::Unit unit)
    : m_path(std::move(path)), m_part(std::move(part)), m_type(std::move(type)), m_unit(unit) {}

bool FieldStatistics::add(double distance, double tolerance, const CaseRef& where) {
  if (m_distances.empty()) {
    m_min_tolerance = m_max_tolerance = tolerance;
  } else {
    m_min_tolerance = std::min(m_min_tolerance, tolerance);
    m_max_tolerance = std::max(m_max_tolerance, tolerance);
  }
  m_distances.push_back(distance);
  if (!within(distance, tolerance))
    ++m_beyond;
  if (comparable(distance) > m_worst_distance) {
    m_worst_distance = comparable(distance);
    m_worst = where;
    m_worst_detail = nullptr;
    return true;
  }
  return false;
}

double FieldStatistics::max() const {
  if (m_distances.empty())
    return std::numeric_limits<double>::quiet_NaN();
  return m_worst_distance;
}

double FieldStatistics::mean() const {
  if (m_distances.empty())
    return std::numeric_limits<double>::quiet_NaN();
  double sum = 0.0;
  for (double d : m_distances)
    sum += comparable(d);
  return sum / static_cast<double>(m_distances.size());
}

double FieldStatistics::fraction_within() const {
  if (m_distances.empty())
    return 1.0;
  return 1.0 - static_cast<double>(m_beyond) / static_cast<double>(m_distances.size());
}

nlohmann::json field_value(const nlohmann::ordered_json& action, const std::string& path) {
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
      return nlohmann::json(value);
    if (end - begin == 1)
      return nlohmann::json(value[begin]);
    nlohmann::json part = nlohmann::json::array();
    for (std::size_t i = begin; i < end; ++i)
      part.push_back(nlohmann::json(value[i]));
    return part;
  } catch (const nlohmann::json::exception&) {
    return nullptr;
  }
}

}  // namespace eq::check
