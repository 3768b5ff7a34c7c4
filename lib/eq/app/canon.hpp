#pragma once
// eq-canon (eq-canon(1)): canonicalize a frame stream, or a record stream whose records
// name images, on one or more threads, output in input order.
//
// Frame streams: the canonical image of each frame on `out`, flushed as it is made, and the
// transform records to -t (io/record_output.hpp). A stream of records (a FIFO, a pipe) gets
// record n, flushed, just before frame n leaves: in a closed loop eq-canon -t rec | policy |
// eq-uncanon -t rec, every frame is answered before the next is read. A file of records is
// committed before the last frame is written (which waits for the end of the input), so that
// in a one-frame pipeline eq-canon -t t.json | policy | eq-uncanon -t t.json the record exists
// before the policy has seen its image. Scores come from the scorer (one per worker), --scores
// or --apply.
//
// Record streams (--records): for each record, the image of the first --image-field is
// canonicalized, every image field is turned by that one transform and written under -O DIR
// (same relative names; io/output_path.hpp refuses names that would leave DIR), the record's
// action fields (-s/-f, pointers into the record) are brought into the canonical frame with
// to_canonical (the paper's training set-up), the image fields are set to the output names,
// the transform record is added as "eq", and the record is written on `out`; unknown fields
// pass through in their place. With --resume a sidecar DIR/NAME.eq.json (NAME the first
// image's input name) holding the output record is committed after the images; a later run
// with --resume reuses it instead of recomputing, when it and every image it names exist.

#include <cstdio>
#include <string>

#include "eq/app/batch_options.hpp"
#include "eq/tool_options.hpp"

namespace eq::app {

struct CanonOptions {
  OrbitOptions orbit;
  ScorerOptions scoring;
  OutputOptions output;
  BatchOptions batch;
  std::string transform_out;  // -t
  std::string scores_path;    // --scores
  bool activations = false;   // --activations
  std::string apply_path;     // --apply
  std::string input = "-";    // IMAGE, or the record file with --records
  // Orbit options given explicitly (they override an --apply record's).
  bool fill_given = false, interpolation_given = false, disk_mask_given = false;

  // Validates the combination; call before any I/O. Throws eq::UsageError.
  void validate() const;
};

// Runs eq-canon; returns the exit status (kExitTrouble when --keep-going skipped records).
int run_canon(const CanonOptions& options, std::FILE* out = stdout);

// The eq-canon command: parses argv and runs (app/run_tool.hpp).
int canon_main(int argc, char** argv);

}  // namespace eq::app
