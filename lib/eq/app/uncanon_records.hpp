#pragma once
// eq-uncanon's record mode (eq-uncanon --records; man eq(7), RECORD STREAMS): records that
// carry their transform record inline, as eq-canon --records writes them, and an action.
//
// For each record the schema's fields (-s/-f, JSON Pointers into the record, such as
// /action/pick) are mapped with the record's own "eq" transform: from_canonical (canonical
// frame -> original frame: replaying or auditing what a policy did) or, with --inverse,
// to_canonical. Everything else, "eq" included, passes through in its place; records come out
// in input order. A record without a valid "eq" is a bad record, reported with its line
// (--keep-going carries on and exits 2 at the end).

#include <cstdio>

#include "eq/action/uncanon.hpp"

namespace eq::app {

struct UncanonRecordOptions {
  bool records = false;     // --records
  bool keep_going = false;  // --keep-going
};

// Runs the record mode; returns the exit status. Throws eq::UsageError for options that make
// no sense here (-t, no fields) and eq::Error for a bad record without --keep-going.
int uncanon_records(const action::UncanonOptions& options, const UncanonRecordOptions& records,
                    std::FILE* out = stdout);

}  // namespace eq::app
