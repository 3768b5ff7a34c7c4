#pragma once
// The values of the options that several eq-* tools share, and their validation. They are
// declared on a command line once, in app/shared_options.hpp, so that they are spelt, defaulted
// and documented the same everywhere (man eq(7), "Common options").
//
//   -g, --group GROUP        C<N> or D<N> (default C4)
//       --canvas POLICY      square (default), keep or diagonal
//       --fill VALUE         value of pixels the input does not cover (default 0)
//       --interp MODE        bilinear (default) or nearest, for inexact elements
//       --disk-mask          fill everything outside the disk inscribed in the canvas
//       --translate MODE     none (default), mass, foreground or peak: centre the input first
//   -m, --scorer SCORER      the scorer (default moments); --list-scorers lists them
//       --tie-tolerance T    scores within T of the best are tied (default 1e-9; a network's
//                            floor is relative to its scores' scale: eq/score/onnx.hpp)
//       --device DEVICE      where a TorchScript network runs: cpu (default), cuda, cuda:N
//       --intra-threads N    threads of one forward pass of a TorchScript network (default 1,
//                            as each -j worker runs its own)
//       --no-probe           trust a network without probing it first (eq/score/onnx.hpp)
//   -o, --format FORMAT      output image format (default: that of the input)
//       --max-pixels N       refuse frames of more pixels (default 268435456)

#include <memory>
#include <optional>
#include <string>

#include "eq/io/frame.hpp"
#include "eq/orbit.hpp"
#include "eq/score/scorer.hpp"

namespace eq {

struct OrbitOptions {
  std::string group = "C4";
  std::string canvas = "square";
  double fill = 0.0;
  std::string interpolation = "bilinear";
  bool disk_mask = false;
  std::string translation = "none";

  // Validates and converts; throws eq::UsageError naming the bad value.
  OrbitSpec spec() const;
};

struct ScorerOptions {
  std::string scorer = "moments";
  double tie_tolerance = 1e-9;
  bool list = false;
  std::string device = "cpu";
  int intra_threads = 1;
  bool no_probe = false;

  std::unique_ptr<Scorer> make() const;
  // Prints the catalogue of scorers on stdout (for --list-scorers).
  static void print_list();
};

struct OutputOptions {
  std::string format;  // empty: the input's
  long long max_pixels = static_cast<long long>(io::Limits{}.max_pixels);

  // Validates the options (call before any I/O) and gives the reader's limits.
  io::Limits limits() const;
  // The format to write `image` in, given the format it came in.
  io::Format format_for(io::Format input, const cv::Mat& image) const;
};

}  // namespace eq
