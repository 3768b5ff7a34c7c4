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

TransformStream::TransformStream(const std::string& path, bool live_actions)
    : m_reader(path, "the transform", false), m_live_actions(live_actions) {
  m_reader.expect_lines();
}

std::optional<TransformRecord> TransformStream::read_record() {
  std::optional<Json> document = m_reader.next();
  if (!document) {
    return std::nullopt;
  }
  try {
    return record_from_json(*document);
  } catch (const Error& e) {
    throw Error(m_reader.where() + ": " + e.what());
  }
}

const TransformRecord& TransformStream::for_action(std::size_t index, const std::string& where) {
  const std::string frame = "frame " + std::to_string(index + 1);
  if (index != m_read) {
    throw Error("internal: transform record " + std::to_string(index + 1) + " asked out of order");
  }
  if (m_live_actions && (m_next_came_first || !m_reader.ready())) {
    throw Error(where + ": an action came before " + frame + " left eq-canon (" + m_reader.name() +
                " had no record for it when the action arrived): the policy printed more than "
                "one line for an earlier frame, or answered before reading its frame");
  }
  std::optional<TransformRecord> record = read_record();
  if (!record) {
    throw Error(where + ": " + frame + " has no transform record: " + m_reader.name() +
                " ended after " + std::to_string(m_read) +
                " records (the policy printed more lines than it was sent frames)");
  }
  ++m_read;
  m_current = std::move(*record);
  return m_current;
}

void TransformStream::next_action_waiting(std::size_t index) {
  if (index + 1 != m_read) {
    throw Error("internal: next_action_waiting(" + std::to_string(index) + ") after " +
                std::to_string(m_read) + " transform records");
  }
  m_next_came_first = m_live_actions && !m_reader.ready();
}

void TransformStream::finish(std::size_t actions) {
  if (actions != m_read) {
    throw Error("internal: " + std::to_string(actions) + " actions but " + std::to_string(m_read) +
                " transform records read");
  }
  if (read_record()) {
    throw Error("frame " + std::to_string(actions + 1) + " got no action: " + m_reader.name() +
                " has its transform record, but the actions ended after " +
                std::to_string(actions) + " (the policy printed no line for a frame, or stopped)");
  }
}

}  // namespace eq::action
