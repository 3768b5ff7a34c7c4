#pragma once
// eq-uncanon's work: map a policy's actions between the canonical and the original frame.
//
// Each action (one JSON document, or JSON Lines; document_reader.hpp) is mapped with the
// transform record of the same position (transform_list.hpp) through its from_canonical
// (canonical -> original) or, with `inverse`, its to_canonical (original -> canonical: turning
// demonstrations into training data), and written as one compact JSON line. The schema and the
// transform are read and checked before the first action is read, so bad options or a bad
// transform produce no output; an error at action n leaves the n - 1 whole lines before it.

#include <cstdio>
#include <string>
#include <vector>

namespace eq::action {

struct UncanonOptions {
  std::string transform;            // -t: a record file, or JSON Lines of records
  std::string schema;               // -s: a schema file or inline JSON; empty = none
  std::vector<std::string> fields;  // -f: field shorthands, appended to the schema's fields
  bool inverse = false;             // --inverse
  std::string input = "-";          // ACTION: a file, "-" = stdin
};

// Throws eq::UsageError for options that cannot work together (no fields; transform and
// actions both on stdin) and eq::Error for bad input; lines already written are whole.
void uncanon(const UncanonOptions& options, std::FILE* out = stdout);

}  // namespace eq::action
