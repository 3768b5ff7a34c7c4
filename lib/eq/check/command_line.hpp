#pragma once
// The command line of eq-check: its two checks, their options, and running the chosen one.
//
//   eq-check canon  [common options] [--tolerance T] [IMAGE...]
//   eq-check policy [common options] (-s SCHEMA | -f POINTER=TYPE...) [--raw] [--tolerance PX]
//                   [--angle-tolerance RAD] [--timeout S] [--policy-format png|pnm|pam]
//                   [--instruction TEXT] [--no-cache] [IMAGE...] -- COMMAND [ARG...]
// Common options: the orbit (-g, --canvas, --fill, --interp, --disk-mask; tool_options.hpp),
// the scorer (-m, --tie-tolerance, --list-scorers), --max-pixels, --json. With no IMAGE, the
// images come from standard input.
//
// In `eq-check policy`, everything after the first "--" is the policy's argument vector, kept
// away from the option parser, so an image named "--" must be written "./--". Every option is
// validated before the first image is read, so a usage error never leaves a partial report.
// run() returns the exit status: 0 no violation, 1 a violation; trouble is thrown (eq::Error).

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "eq/check/verdict.hpp"
#include "eq/io/frame.hpp"
#include "eq/tool_options.hpp"

namespace eq::check {

class CommandLine {
 public:
  // Takes the policy command off argv (see above) and returns the argc left for the parser.
  int take_policy_command(int argc, char** argv);
  // Declares the checks and their options on `app`.
  void add_to(CLI::App& app);
  // Runs the check the parsed command line names.
  int run();

 private:
  int run_canon(const OrbitSpec& spec, Scorer& scorer, const io::Limits& limits);
  int run_policy(const OrbitSpec& spec, Scorer& scorer, const io::Limits& limits);

  CLI::App* m_canon = nullptr;
  CLI::App* m_policy = nullptr;
  CLI::Option* m_pixel_option = nullptr;
  CLI::Option* m_instruction_option = nullptr;
  std::vector<std::string> m_command;
  std::vector<std::string> m_not_a_check;
  OrbitOptions m_orbit;
  ScorerOptions m_scoring;
  long long m_max_pixels = static_cast<long long>(io::Limits{}.max_pixels);
  bool m_json = false;
  bool m_raw = false;
  bool m_no_cache = false;
  std::vector<std::string> m_images;
  std::vector<std::string> m_fields;
  std::string m_schema;
  std::string m_policy_format = "png";
  std::string m_instruction;
  double m_image_tolerance = kDefaultImageTolerance;
  double m_pixel_tolerance = 0.0;
  double m_angle_tolerance = kDefaultAngleTolerance;
  double m_timeout = 10.0;
};

}  // namespace eq::check
