#pragma once
// The transform records an action stream is mapped with (eq-canon -t writes them).
//
// A transform file holds one record (one JSON object, which then serves every action) or JSON
// Lines of records, the n-th for the n-th action. Every record is read and validated up front
// (record_from_json), so a bad transform stops a run before any output.

#include <cstddef>
#include <string>
#include <vector>

#include "eq/record.hpp"

namespace eq::action {

class TransformList {
 public:
  // Reads `path` ("-" = stdin). Throws eq::Error naming the file (and the line) for a file
  // that cannot be read, holds no record, or holds a record record_from_json rejects.
  static TransformList read(const std::string& path);

  std::size_t size() const { return m_records.size(); }
  // The record for action `index` (0-based), which `where` names for the message thrown when
  // there is none: the only record, or the index-th.
  const TransformRecord& for_action(std::size_t index, const std::string& where) const;

 private:
  std::vector<TransformRecord> m_records;
  std::string m_name;
};

}  // namespace eq::action
