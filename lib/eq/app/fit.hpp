#pragma once
// eq-fit (eq-fit(1)): fit a scorer to images assumed upright (the canonicalization prior of
// Mondal et al. 2023) and write its model: the linear fitted scorer (-m fitted:MODEL.json), or
// with --network a network trained in the TorchScript plug-in (-m torchscript:MODEL.pt, its
// pre-processing file beside it; score/network_fit.hpp). The report goes to `out` as one JSON
// line: for the linear model the training report of the model file (score/fit.hpp) with
// "model" and "group" added; for a network fit_network's.

#include <cstdio>
#include <string>

#include "eq/io/frame.hpp"
#include "eq/score/features.hpp"
#include "eq/score/fit.hpp"
#include "eq/score/fit_inputs.hpp"
#include "eq/score/network_fit.hpp"
#include "eq/tool_options.hpp"

namespace eq::app {

struct FitToolOptions {
  OrbitOptions orbit;
  FeatureSpec features;
  FitOptions fitting;
  FitInputs inputs;
  // --dataset FORMAT, -i KEY, --every N: the images of HDF5 files or RLDS shards (the INPUTs)
  // instead of a folder or a frame stream; every_given: --every was on the command line.
  bool every_given = false;
  std::string model_path;  // --model FILE, required
  long long max_pixels = static_cast<long long>(io::Limits{}.max_pixels);
  std::string network;             // --network gcnn|refcnn; empty: the linear model
  NetworkFitOptions net;           // its options
  std::string preprocessing_path;  // --preprocessing FILE; empty: MODEL with .json
  // The options given on the command line that belong to the other kind of model, for the
  // message that refuses them ("--thumbnail" without --network is fine, with it is not).
  std::vector<std::string> linear_options_given, network_options_given;

  // Throws eq::UsageError naming the bad value.
  void validate() const;
};

// Fits, writes the model file (atomically) and the report; returns the exit status. Throws
// eq::Error for bad or missing images.
int run_fit(const FitToolOptions& options, std::FILE* out = stdout);

// The eq-fit command: parses argv and runs (app/run_tool.hpp).
int fit_main(int argc, char** argv);

}  // namespace eq::app
