#pragma once
// Record streams (man eq(7), RECORD STREAMS): JSON Lines, one record per frame, worked on in
// parallel and written in input order.
//
// run_records() reads the record file (or standard input) line by line, skipping blank lines,
// and gives each record, parsed as an ordered JSON object (unknown fields keep their place), to
// `work`, which returns the output record as one compact line or throws eq::Error when the
// record is bad. Output lines are written to `out` in input order, each flushed whole. Up to
// 2 x threads records are in flight, so memory does not grow with the stream.
//
// A bad record (not JSON, not an object, a missing or unreadable image, ...) is reported as
// "'recs.jsonl' line 7: message". Without keep_going it stops the run: the error is thrown
// after the records before it have been written. With keep_going it is printed on stderr, the
// record gets no output line, and the run carries on; the result is then kExitTrouble.

#include <cstdio>
#include <functional>
#include <optional>
#include <string>

#include "eq/action/json.hpp"

namespace eq::batch {

struct RecordRun {
  std::string input = "-";    // the record file, "-" = standard input
  int threads = 1;            // workers (worker_count() already applied)
  bool keep_going = false;    // --keep-going
  bool progress = true;       // draw the progress line when stderr is a terminal
  std::optional<long> total;  // frames expected, for the ETA (--total, or counted)
};

// `work(record, worker)`: the output line for one record (without '\n'); `worker` is the
// index of the thread (0 .. threads-1).
using RecordWork = std::function<std::string(action::Json& record, int worker)>;

// Returns kExitSuccess, or kExitTrouble when keep_going skipped bad records. Throws eq::Error
// for a bad record without keep_going, and when the input cannot be read or output written.
int run_records(const RecordRun& run, const RecordWork& work, std::FILE* out = stdout);

// The folder relative image paths of records are taken against: `root` when given, else the
// record file's folder ("." for standard input or a file in the current folder).
std::string record_root(const std::string& root, const std::string& input);

// `path` taken against `root` (an absolute `path` is kept).
std::string resolve_path(const std::string& root, const std::string& path);

}  // namespace eq::batch
