#pragma once
// The pieces the audits' reports share (report.hpp): a text table, numbers as text and JSON,
// the header line's orbit summary, and the table and JSON of action fields (the policy and runs
// audits). Internal to the report sources of lib/eq/check.

#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "eq/check/verdict.hpp"
#include "eq/orbit.hpp"

namespace eq::check {

// A number as JSON: null when it is not finite.
nlohmann::json number_json(double value);

// "1 image", "3 images".
std::string plural(long n, const std::string& word);

// A value as the text reports show it: its JSON, cut after kShownValueChars characters with
// "... (N characters; --json has it whole)", so that a map (thousands of numbers) does not
// swamp the report.
inline constexpr std::size_t kShownValueChars = 160;
std::string shown_value(const std::string& dumped);
template <typename Json>
std::string shown_value(const Json& value) {
  return shown_value(value.dump());
}

// A table whose columns are as wide as their widest cell, separated by two spaces.
class Table {
 public:
  void row(std::vector<std::string> cells) { m_rows.push_back(std::move(cells)); }
  void print(std::ostream& out) const;

 private:
  std::vector<std::vector<std::string>> m_rows;
};

// "C4, scorer moments, canvas square[, disk mask][, translate mass]".
std::string spec_summary(const OrbitSpec& spec, const std::string& scorer);

// The table of action fields (policy and runs audits), then each failing field's worst case;
// returns the number of distances.
long print_fields(const std::vector<FieldStatistics>& fields, const Group& group,
                  std::ostream& out);

// The "fields" member of the policy and runs reports (report.hpp).
nlohmann::json fields_json(const std::vector<FieldStatistics>& statistics);

}  // namespace eq::check
