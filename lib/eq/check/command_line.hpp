#pragma once
// The command line of eq-check: its four checks, their options, and running the chosen one.
//
//   eq-check canon  [common] [inputs] [--tolerance T] [--sheet FILE.png]
//   eq-check policy [common] [inputs] [schema] [--raw] [tolerances] [--timeout S]
//                   [--policy-format png|pnm|pam] [--instruction TEXT] [--no-cache] [--stream]
//                   [--sheet FILE.png] -- COMMAND [ARG...]
//   eq-check scorer [common] [inputs] [--tolerance T] [--timeout S] [--activations]
//                   [--scorer-format png|pnm|pam] [--stream] [-- COMMAND [ARG...]]
//   eq-check runs   [common] [schema] [tolerances] [--root DIR] [LOG]
// Schema: --preset NAME, -s SCHEMA, -f POINTER=TYPE... (at least one), --bounds FILE,
// --bounds-key KEY, read as eq-uncanon reads them (action::read_schema). Tolerances, one per
// unit (verdict.hpp): --pixel-tolerance PX (old spelling --tolerance), --angle-tolerance RAD,
// --world-tolerance W, --map-tolerance FRACTION, --invariant-tolerance D.
// Common options: the orbit (-g, --canvas, --fill, --interp, --disk-mask; tool_options.hpp),
// the scorer (-m, --tie-tolerance, --list-scorers), --max-pixels, --json. Inputs: IMAGE...
// (files or frame streams), --records FILE (a record stream), --root DIR, --image-field
// POINTER; with neither IMAGE nor --records, the images come from standard input (and the log
// of `runs`, when LOG is not given).
//
// In `eq-check policy` and `eq-check scorer`, everything after the first "--" is the external
// command's argument vector, kept away from the option parser, so an image named "--" must be
// written "./--". Every option is validated before the first image is read, so a usage error
// never leaves a partial report. run() returns the exit status: 0 no violation, 1 a violation,
// 2 (runs only) an unreadable record; other trouble is thrown (eq::Error).

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "eq/action/schema.hpp"
#include "eq/action/uncanon.hpp"
#include "eq/check/inputs.hpp"
#include "eq/check/verdict.hpp"
#include "eq/io/frame.hpp"
#include "eq/tool_options.hpp"

namespace eq::check {

class CommandLine {
 public:
  // Takes the external command off argv (see above) and returns the argc left for the parser.
  int take_command(int argc, char** argv);
  // Declares the checks and their options on `app`.
  void add_to(CLI::App& app);
  // Runs the check the parsed command line names.
  int run();

 private:
  int run_canon(const OrbitSpec& spec, Scorer& scorer, const io::Limits& limits);
  int run_policy(const OrbitSpec& spec, Scorer& scorer, const io::Limits& limits);
  int run_scorer(const OrbitSpec& spec, const io::Limits& limits);
  int run_runs(const OrbitSpec& spec, Scorer& scorer, const io::Limits& limits);
  action::Schema schema(const std::string& check) const;
  Tolerances action_tolerances() const;
  InputSet inputs() const;

  CLI::App* m_canon = nullptr;
  CLI::App* m_policy = nullptr;
  CLI::App* m_scorer = nullptr;
  CLI::App* m_runs = nullptr;
  CLI::Option* m_instruction_option = nullptr;
  std::vector<CLI::Option*> m_pixel_options;
  std::vector<CLI::Option*> m_world_options;
  std::vector<CLI::Option*> m_map_options;
  CLI::Option* m_score_tolerance_option = nullptr;
  std::vector<std::string> m_command;
  bool m_command_given = false;
  std::vector<std::string> m_not_a_check;
  OrbitOptions m_orbit;
  ScorerOptions m_scoring;
  long long m_max_pixels = static_cast<long long>(io::Limits{}.max_pixels);
  bool m_json = false;
  bool m_raw = false;
  bool m_no_cache = false;
  bool m_stream = false;
  bool m_activations = false;
  std::vector<std::string> m_images;
  std::string m_records;
  std::string m_root;
  std::string m_image_field = kDefaultImageField;
  std::string m_log = "-";
  std::string m_sheet;
  std::vector<std::string> m_fields;
  std::string m_schema;
  std::string m_policy_format = "png";
  std::string m_scorer_format = "png";
  std::string m_instruction;
  double m_image_tolerance = kDefaultImageTolerance;
  double m_pixel_tolerance = 0.0;
  double m_score_tolerance = 0.0;
  double m_angle_tolerance = kDefaultAngleTolerance;
  double m_world_tolerance = 0.0;
  double m_map_tolerance = 0.0;
  double m_invariant_tolerance = 0.0;
  action::WorldOptions m_world;  // --preset, --bounds, --bounds-key
  double m_timeout = 10.0;
};

}  // namespace eq::check
