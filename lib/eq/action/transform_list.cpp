#include "eq/action/transform_list.hpp"

#include "eq/action/document_reader.hpp"
#include "eq/error.hpp"

namespace eq::action {

TransformList TransformList::read(const std::string& path) {
  TransformList list;
  DocumentReader reader(path, "the transform");
  list.m_name = reader.name();
  while (auto document = reader.next()) {
    try {
      list.m_records.push_back(record_from_json(*document));
    } catch (const Error& e) {
      // Group and canvas names throw UsageError; in a file they are bad input, not bad usage.
      throw Error(reader.where() + ": " + e.what());
    }
  }
  if (list.m_records.empty()) {
    throw Error(list.m_name + " holds no transform record");
  }
  return list;
}

const TransformRecord& TransformList::for_action(std::size_t index,
                                                 const std::string& where) const {
  if (m_records.size() == 1) {
    return m_records.front();
  }
  if (index >= m_records.size()) {
    throw Error(where + " has no transform record: " + m_name + " holds " +
                std::to_string(m_records.size()) + " records, one per action");
  }
  return m_records[index];
}

}  // namespace eq::action
