#pragma once
// eq-score (eq-score(1)): the score of every orbit element of each frame and the
// element a canonicalizer would choose, as one transform record per frame on `out`, in input
// order, on one or more threads (one scorer per worker).
//
// Frame streams: one record per frame, with "frame" (1-based) added. Record streams
// (--records): each record, its unknown fields in place, with the transform record of the
// image its first --image-field names added as "eq" (no image is written).

#include <cstdio>
#include <string>

#include "eq/app/batch_options.hpp"
#include "eq/tool_options.hpp"

namespace eq::app {

struct ScoreOptions {
  OrbitOptions orbit;
  ScorerOptions scoring;
  long long max_pixels = static_cast<long long>(io::Limits{}.max_pixels);
  BatchOptions batch;
  std::string input = "-";

  // Validates the combination, before any I/O; throws eq::UsageError.
  void validate() const;
};

// Runs eq-score; returns the exit status (kExitTrouble when --keep-going skipped records).
int run_score(const ScoreOptions& options, std::FILE* out = stdout);

// The eq-score command: parses argv and runs (app/run_tool.hpp).
int score_main(int argc, char** argv);

}  // namespace eq::app
