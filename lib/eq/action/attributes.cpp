#include "eq/action/attributes.hpp"

#include <cmath>

#include "eq/diagnostics.hpp"
#include "eq/error.hpp"

namespace eq::action {

Attributes::Attributes(const Json& field, std::string where)
    : m_field(field), m_where(std::move(where)) {}

bool Attributes::has(const std::string& key) const {
  return m_field.contains(key);
}

const Json& Attributes::value(const std::string& key) {
  m_read.insert(key);
  return m_field.at(key);
}

void Attributes::bad(const std::string& key, const std::string& expected) const {
  throw Error(m_where + ": \"" + key + "\" must be " + expected + ", not " + show(m_field.at(key)));
}

const Json* Attributes::find(const std::string& key) {
  return has(key) ? &value(key) : nullptr;
}

std::optional<std::string> Attributes::text(const std::string& key) {
  if (!has(key)) {
    return std::nullopt;
  }
  const Json& v = value(key);
  if (!v.is_string()) {
    bad(key, "a string");
  }
  return v.get<std::string>();
}

std::string Attributes::choice(const std::string& key, const std::vector<std::string>& names,
                               const std::string& fallback) {
  if (!has(key)) {
    return fallback;
  }
  const Json& v = value(key);
  std::string expected;
  for (std::size_t i = 0; i < names.size(); ++i) {
    expected += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + ("\"" + names[i] + "\"");
  }
  if (!v.is_string()) {
    bad(key, expected);
  }
  const std::string name = v.get<std::string>();
  for (const auto& known : names) {
    if (name == known) {
      return name;
    }
  }
  throw Error(m_where + ": \"" + key + "\" must be " + expected + ", not " + show(v) +
              did_you_mean(name, names));
}

std::optional<double> Attributes::number(const std::string& key) {
  if (!has(key)) {
    return std::nullopt;
  }
  const Json& v = value(key);
  if (!v.is_number() || !std::isfinite(v.get<double>())) {
    bad(key, "a number");
  }
  return v.get<double>();
}

std::optional<std::pair<double, double>> Attributes::interval(const std::string& key) {
  if (!has(key)) {
    return std::nullopt;
  }
  const Json& v = value(key);
  const char* expected = "[lo, hi] in numbers with lo < hi";
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number()) {
    bad(key, expected);
  }
  const double lo = v[0].get<double>();
  const double hi = v[1].get<double>();
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi)) {
    bad(key, expected);
  }
  return std::pair(lo, hi);
}

std::optional<std::pair<std::size_t, std::size_t>> Attributes::index_range(const std::string& key) {
  if (!has(key)) {
    return std::nullopt;
  }
  const Json& v = value(key);
  const char* expected = "[begin, end] in integers with 0 <= begin < end";
  if (!v.is_array() || v.size() != 2 || !v[0].is_number_integer() || !v[1].is_number_integer()) {
    bad(key, expected);
  }
  const long long begin = v[0].get<long long>();
  const long long end = v[1].get<long long>();
  if (begin < 0 || end <= begin || end > (1LL << 30)) {
    bad(key, expected);
  }
  return std::pair(static_cast<std::size_t>(begin), static_cast<std::size_t>(end));
}

void Attributes::check_all_read(const std::string& type,
                                const std::vector<std::string>& known) const {
  for (const auto& [key, v] : m_field.items()) {
    if (m_read.count(key) == 0) {
      throw Error(m_where + ": " + type + " has no attribute \"" + key + "\"" +
                  did_you_mean(key, known));
    }
  }
}

}  // namespace eq::action
