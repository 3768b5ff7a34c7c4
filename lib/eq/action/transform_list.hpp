#pragma once
// The transform records an action stream is mapped with (eq-canon -t writes them).
//
// TransformList: a transform file holds one record (one JSON object, which then serves every
// action) or JSON Lines of records, the n-th for the n-th action. Every record is read and
// validated up front (record_from_json), so a bad transform stops a run before any output.
//
// TransformStream: records that arrive as the frames leave (eq-canon -t naming a FIFO, a pipe,
// /dev/fd/N: io/record_output.hpp). Record n is read when action n has arrived, never before,
// and the two streams are checked to stay in step (man eq(7), CLOSED LOOP):
//   - when the actions are live too (a pipe, a FIFO, a terminal), record n must already be
//     there when action n arrives: eq-canon writes it before frame n leaves, so a policy can
//     answer frame n only after it. An action that comes first is an extra line (the policy
//     printed two lines for an earlier frame, or answered before reading its frame). It is
//     seen when action n + 1 is already waiting while action n is mapped, before action n
//     leaves (next_action_waiting(): in a closed loop frame n + 1 cannot exist before then),
//     and otherwise when it is read (if the next frame left before the extra line arrived, a
//     later action is the one refused: the one that finds no record at the latest). Answers
//     that echo their frame ("eq_frame", frame_echo.hpp) are checked exactly instead;
//   - records that end before the actions, or a record left over when the actions end (a frame
//     the policy printed no line for), are errors naming the frame.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "eq/action/document_reader.hpp"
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

class TransformStream {
 public:
  // Opens `path` without waiting for a FIFO's writer (records are read only after their frame
  // has left the writer, which has then opened it; a writer that never comes is an empty
  // stream, not a hang). `live_actions`: the actions come from a stream too, so record n must
  // be there when action n arrives (see above).
  TransformStream(const std::string& path, bool live_actions);

  // The record of frame index + 1 (0-based `index`, one call per action, in order), for the
  // action `where` names ("standard input line 5"). Throws eq::Error naming the frame when the
  // streams are out of step, or when the record is bad.
  const TransformRecord& for_action(std::size_t index, const std::string& where);
  // Says that the action after action `index` is already waiting, before action `index` is passed
  // on. If the records have none for it yet (record index + 2 is not there and the records have
  // not ended), that action came before its frame left eq-canon: the next for_action() refuses it
  // (when the actions are live). A record appears, never vanishes, so this is sound however late
  // the caller looks.
  void next_action_waiting(std::size_t index);
  // After the last action (`actions` of them): throws eq::Error naming the first frame that got
  // no action when another record follows. Waits for the record stream to end.
  void finish(std::size_t actions);

 private:
  std::optional<TransformRecord> read_record();

  DocumentReader m_reader;
  bool m_live_actions;
  std::size_t m_read = 0;
  bool m_next_came_first = false;  // next_action_waiting() found no record for the next action
  TransformRecord m_current;
};

}  // namespace eq::action
