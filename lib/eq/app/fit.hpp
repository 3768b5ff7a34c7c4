#pragma once
// eq-fit (eq-fit(1)): fit the fitted scorer from images assumed upright (the canonicalization
// prior of Mondal et al. 2023) and write its model file, for eq-score, eq-canon and eq-check
// -m fitted:MODEL. The fit's report goes to `out` as one JSON line: the training report of the
// model file (score/fit.hpp) with "model" and "group" added.

#include <cstdio>
#include <string>

#include "eq/io/frame.hpp"
#include "eq/score/features.hpp"
#include "eq/score/fit.hpp"
#include "eq/score/fit_inputs.hpp"
#include "eq/tool_options.hpp"

namespace eq::app {

struct FitToolOptions {
  OrbitOptions orbit;
  FeatureSpec features;
  FitOptions fitting;
  FitInputs inputs;
  std::string model_path;  // --model FILE, required
  long long max_pixels = static_cast<long long>(io::Limits{}.max_pixels);

  // Throws eq::UsageError naming the bad value.
  void validate() const;
};

// Fits, writes the model file (atomically) and the report; returns the exit status. Throws
// eq::Error for bad or missing images.
int run_fit(const FitToolOptions& options, std::FILE* out = stdout);

// The eq-fit command: parses argv and runs (app/run_tool.hpp).
int fit_main(int argc, char** argv);

}  // namespace eq::app
