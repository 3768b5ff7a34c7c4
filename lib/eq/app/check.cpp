#include "eq/app/check.hpp"

#include <CLI/CLI.hpp>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "eq/action/schema.hpp"
#include "eq/action/uncanon.hpp"
#include "eq/app/run_tool.hpp"
#include "eq/app/shared_options.hpp"
#include "eq/check/inputs.hpp"
#include "eq/check/verdict.hpp"
#include "eq/io/frame.hpp"
#include "eq/tool_options.hpp"

#include "eq/check/canon_audit.hpp"
#include "eq/check/contact_sheet.hpp"
#include "eq/check/policy_audit.hpp"
#include "eq/check/report.hpp"
#include "eq/check/runs_audit.hpp"
#include "eq/check/scorer_audit.hpp"
#include "eq/diagnostics.hpp"
#include "eq/error.hpp"
#include "eq/jsonl.hpp"
#include "eq/score/command_scorer.hpp"

namespace eq::app {
namespace {

using namespace eq::check;  // this file is the front end of check/ alone

const std::vector<std::string> kChecks = {"canon", "policy", "scorer", "runs"};

template <typename Audit>
void print(const Audit& audit, bool as_json) {
  if (as_json) {
    write_json_line(to_json(audit));
  } else {
    print_report(audit, std::cout);
  }
}

void check_sheet_path(const std::string& path) {
  if (path == "-")
    throw UsageError("--sheet needs a file name: the report is on standard output");
}

// The command line of eq-check (eq-check(1)): its four checks, their options, and running the
// chosen one.
//
//   eq-check canon  [common] [inputs] [--image-tolerance T] [--sheet FILE.png]
//   eq-check policy [common] [inputs] [schema] [--raw] [tolerances] [--timeout S]
//                   [--policy-format png|pnm|pam] [--instruction TEXT] [--no-cache] [--stream]
//                   [--sheet FILE.png] -- COMMAND [ARG...]
//   eq-check scorer [common] [inputs] [--score-tolerance T] [--timeout S] [--activations]
//                   [--scorer-format png|pnm|pam] [--stream] [-- COMMAND [ARG...]]
//   eq-check runs   [common] [schema] [tolerances] [--root DIR] [LOG]
// Schema: --preset NAME, -s SCHEMA, -f POINTER=TYPE... (at least one), --bounds FILE,
// --bounds-key KEY, read as eq-uncanon reads them (action::read_schema). Tolerances, one per
// unit (verdict.hpp): --pixel-tolerance PX (old spelling --tolerance), --angle-tolerance RAD,
// --world-tolerance W, --map-tolerance FRACTION, --invariant-tolerance D. Each tolerance is
// named by its unit; --tolerance, the old spelling of each check's first one, is still read.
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

}  // namespace

int CommandLine::take_command(int argc, char** argv) {
  if (argc < 2 || (std::string(argv[1]) != "policy" && std::string(argv[1]) != "scorer"))
    return argc;
  for (int i = 2; i < argc; ++i) {
    if (std::string(argv[i]) == "--") {
      m_command.assign(argv + i + 1, argv + argc);
      m_command_given = true;
      return i;
    }
  }
  return argc;
}

void CommandLine::add_to(CLI::App& app) {
  // The check is a subcommand; anything else in its place is caught, to be named in run().
  app.require_subcommand(0, 1);
  app.add_option("CHECK", m_not_a_check)->group("");
  m_canon = app.add_subcommand(
      "canon", "check canon(g.I) == canon(I) and g_est(g.I) == g g_est(I) on every element");
  m_policy = app.add_subcommand(
      "policy", "check W(g.I) == rho(g) W(I) for the wrapped policy W (P itself with --raw)");
  m_scorer = app.add_subcommand(
      "scorer", "check s_j(g.I) == s_jg(I): the scorer (or -- COMMAND) is equivariant");
  m_runs = app.add_subcommand(
      "runs", "check a log of runs: executed == rho(record) canonical, record == canon(obs)");
  m_policy->footer(
      "The policy: -- COMMAND [ARG...] after the images, run without a shell; one image on its "
      "stdin (or in the file an ARG \"{}\" names), one JSON action on its stdout; with --stream, "
      "started once for all the images, one JSON line per frame. See eq-check(1).");
  m_scorer->footer(
      "An external scorer: -- COMMAND [ARG...] after the images, run without a shell; the "
      "orbit's |G| images on its stdin as a PNG stream, |G| numbers (a JSON array) on its "
      "stdout; with --stream, started once, one line per orbit. See eq-check(1).");
  m_runs->footer(
      "The log: JSON Lines of {observation, transform, canonical_action, "
      "executed_action, instruction}. See eq-check(1).");
  for (CLI::App* sub : {m_canon, m_policy, m_scorer, m_runs}) {
    add_orbit_options(*sub, m_orbit);
    add_scorer_options(*sub, m_scoring);
    add_max_pixels_option(*sub, m_max_pixels);
    sub->add_flag("--json", m_json, "print one JSON document instead of the table");
    sub->add_option("--root", m_root, "folder for relative paths in records (default: theirs)")
        ->type_name("DIR");
  }
  for (CLI::App* sub : {m_canon, m_policy, m_scorer}) {
    sub->add_option("--records", m_records, "a record stream (JSON Lines) naming images")
        ->type_name("FILE");
    sub->add_option("--image-field", m_image_field, "where a record names its image")
        ->type_name("POINTER")
        ->capture_default_str();
    sub->add_option("IMAGE", m_images, "input images or frame streams (- for stdin)")
        ->type_name("");
  }
  for (CLI::App* sub : {m_canon, m_policy}) {
    sub->add_option("--sheet", m_sheet, "also draw a contact sheet into FILE.png")
        ->type_name("FILE");
  }
  m_canon
      ->add_option("--image-tolerance,--tolerance", m_image_tolerance,
                   "mean absolute difference (in sample units) allowed between canonical "
                   "images of an interpolated orbit (--tolerance is the old spelling)")
      ->capture_default_str()
      ->type_name("T");
  for (CLI::App* sub : {m_policy, m_runs}) {
    add_schema_options(*sub, m_world);
    add_action_field_options(*sub, m_schema, m_fields, "the action");
    m_pixel_options.push_back(
        sub->add_option("--pixel-tolerance,--tolerance", m_pixel_tolerance,
                        "pixel tolerance (default 1e-6 for exact orbits, 1.0 for interpolated "
                        "ones; --tolerance is the old spelling)")
            ->type_name("PX"));
    sub->add_option("--angle-tolerance", m_angle_tolerance, "angle tolerance in radians")
        ->type_name("RAD")
        ->capture_default_str();
    m_world_options.push_back(
        sub->add_option("--world-tolerance", m_world_tolerance,
                        "world tolerance in the calibration's unit (default: the pixel "
                        "tolerance times the calibration's pixel size, at least 1e-6)")
            ->type_name("W"));
    m_map_options.push_back(
        sub->add_option("--map-tolerance", m_map_tolerance,
                        "map tolerance as a fraction of the expected map's range (default 1e-6 "
                        "for exact orbits, 0.1 for interpolated ones)")
            ->type_name("FRACTION"));
    sub->add_option("--invariant-tolerance", m_invariant_tolerance,
                    "how far invariant numbers may differ")
        ->type_name("D")
        ->capture_default_str();
  }
  m_policy->add_flag("--raw", m_raw, "check the policy itself, without canonicalization");
  for (CLI::App* sub : {m_policy, m_scorer}) {
    sub->add_option("--timeout", m_timeout,
                    "seconds one run of the command may take (with --stream: one answer)")
        ->capture_default_str()
        ->type_name("SECONDS");
    sub->add_flag("--stream", m_stream,
                  "start the command once: the frames one after another on its stdin, one JSON "
                  "line per answer on its stdout");
  }
  m_policy
      ->add_option("--policy-format", m_policy_format,
                   "image format the policy reads: png, pnm or pam")
      ->capture_default_str()
      ->type_name("FORMAT");
  m_instruction_option =
      m_policy->add_option("--instruction", m_instruction, "given to the policy as EQ_INSTRUCTION")
          ->type_name("TEXT");
  m_policy->add_flag("--no-cache", m_no_cache,
                     "run the policy again on an image it has already answered");
  m_score_tolerance_option =
      m_scorer
          ->add_option(
              "--score-tolerance,--tolerance", m_score_tolerance,
              "score deviation allowed, in score units (default 1e-9 for exact orbits, 1e-3 for "
              "interpolated ones; --tolerance is the old spelling)")
          ->type_name("T");
  m_scorer
      ->add_option("--scorer-format", m_scorer_format,
                   "image format the scorer command reads: png, pnm or pam")
      ->capture_default_str()
      ->type_name("FORMAT");
  m_scorer->add_flag("--activations", m_activations,
                     "the command prints activations a_j; scores are s_i = a_{i^-1}");
  m_runs->add_option("LOG", m_log, "the run log, JSON Lines (- for stdin)")
      ->capture_default_str()
      ->type_name("");
}

InputSet CommandLine::inputs() const {
  InputSet inputs{m_images, m_records, m_root, m_image_field};
  if (inputs.paths.empty() && inputs.records.empty())
    inputs.paths.push_back("-");
  check_image_field(inputs.image_field);
  return inputs;
}

action::Schema CommandLine::schema(const std::string& check) const {
  if (m_world.preset.empty() && m_schema.empty() && m_fields.empty()) {
    throw UsageError("the " + check +
                     " check needs an action schema: --preset NAME, -s SCHEMA or -f POINTER=TYPE");
  }
  action::UncanonOptions options;
  options.schema = m_schema;
  options.fields = m_fields;
  options.world = m_world;
  return action::read_schema(options);
}

Tolerances CommandLine::action_tolerances() const {
  // A tolerance whose default depends on the orbit is set only when one of its options (one
  // per subcommand) was given.
  const auto given = [](const std::vector<CLI::Option*>& options, double value,
                        const std::string& name) -> std::optional<double> {
    for (const CLI::Option* option : options) {
      if (option->count() > 0) {
        check_tolerance(value, name);
        return value;
      }
    }
    return std::nullopt;
  };
  Tolerances tolerances;
  tolerances.pixels = given(m_pixel_options, m_pixel_tolerance, "--pixel-tolerance");
  tolerances.world = given(m_world_options, m_world_tolerance, "--world-tolerance");
  tolerances.map = given(m_map_options, m_map_tolerance, "--map-tolerance");
  check_tolerance(m_angle_tolerance, "--angle-tolerance");
  tolerances.angle_radians = m_angle_tolerance;
  check_tolerance(m_invariant_tolerance, "--invariant-tolerance");
  tolerances.invariant = m_invariant_tolerance;
  return tolerances;
}

int CommandLine::run() {
  if (!m_canon->parsed() && !m_policy->parsed() && !m_scorer->parsed() && !m_runs->parsed()) {
    if (m_not_a_check.empty())
      throw UsageError("name a check: canon, policy, scorer or runs");
    throw UsageError("unknown check " + quote(m_not_a_check[0]) +
                     did_you_mean(m_not_a_check[0], kChecks) +
                     "; known: canon, policy, scorer, runs");
  }
  if (m_scoring.list) {
    ScorerOptions::print_list();
    return kExitSuccess;
  }
  const OrbitSpec spec = m_orbit.spec();
  if (m_max_pixels < 1)
    throw UsageError("--max-pixels must be at least 1");
  const io::Limits limits{static_cast<std::uint64_t>(m_max_pixels)};
  if (m_scorer->parsed())
    return run_scorer(spec, limits);
  const auto scorer = m_scoring.make();
  if (m_canon->parsed())
    return run_canon(spec, *scorer, limits);
  if (m_policy->parsed())
    return run_policy(spec, *scorer, limits);
  return run_runs(spec, *scorer, limits);
}

int CommandLine::run_canon(const OrbitSpec& spec, Scorer& scorer, const io::Limits& limits) {
  check_tolerance(m_image_tolerance, "--image-tolerance");
  check_sheet_path(m_sheet);
  const CanonAuditOptions options{spec, m_scoring.tie_tolerance, m_image_tolerance, limits};
  ContactSheet sheet("eq-check canon, " + spec.group.name() +
                     ": green = the canonical element i*, red = invariance or consistency fails");
  const CanonAudit audit =
      run_canon_audit(inputs(), options, scorer, m_sheet.empty() ? nullptr : &sheet);
  if (!m_sheet.empty())
    sheet.write(m_sheet);
  print(audit, m_json);
  return verdict_status(audit.violations());
}

int CommandLine::run_policy(const OrbitSpec& spec, Scorer& scorer, const io::Limits& limits) {
  if (m_command.empty()) {
    throw UsageError(
        "the policy check needs a policy command after the images: -- COMMAND [ARG...]");
  }
  const action::Schema action_schema = schema("policy");
  const Tolerances tolerances = action_tolerances();
  check_sheet_path(m_sheet);
  const InputSet input_set = inputs();

  PolicyCommand command;
  command.argv = m_command;
  command.format = io::parse_format(m_policy_format);
  command.timeout_seconds = m_timeout;
  if (m_instruction_option->count() > 0)
    command.instruction = m_instruction;
  command.cache = !m_no_cache;
  std::unique_ptr<CachingPolicy> policy;
  StreamPolicy* stream = nullptr;
  if (m_stream) {
    auto persistent = std::make_unique<StreamPolicy>(command);
    stream = persistent.get();
    policy = std::move(persistent);
  } else {
    policy = std::make_unique<CommandPolicy>(command);
  }

  const PolicyAuditOptions options{spec, m_scoring.tie_tolerance, m_raw, tolerances, limits};
  ContactSheet sheet("eq-check policy, " + spec.group.name() +
                     ": red dots/arrows = action found on g.I, white rings = rho(g) A(I) "
                     "expected; green = canonical element, red box = violation");
  const PolicyAudit audit = run_policy_audit(input_set, options, action_schema, *policy, scorer,
                                             m_sheet.empty() ? nullptr : &sheet);
  if (stream)
    stream->finish();
  if (!m_sheet.empty())
    sheet.write(m_sheet);
  print(audit, m_json);
  return verdict_status(audit.violations());
}

int CommandLine::run_scorer(const OrbitSpec& spec, const io::Limits& limits) {
  ScorerAuditOptions options{spec, std::nullopt, limits};
  if (m_score_tolerance_option->count() > 0) {
    check_tolerance(m_score_tolerance, "--score-tolerance");
    options.tolerance = m_score_tolerance;
  }
  std::unique_ptr<Scorer> scorer;
  CommandScorer* command = nullptr;
  if (m_command_given) {
    if (m_scorer->get_option("--scorer")->count() > 0)
      throw UsageError("give either -m SCORER or -- COMMAND, not both");
    auto external = std::make_unique<CommandScorer>(ScorerCommand{
        m_command, m_timeout, m_activations, io::parse_format(m_scorer_format), m_stream});
    command = external.get();
    scorer = std::move(external);
  } else {
    if (m_activations || m_stream || m_scorer->get_option("--scorer-format")->count() > 0) {
      throw UsageError(
          "--activations, --scorer-format and --stream are for a scorer command: -- COMMAND");
    }
    // Without the load-time probe: it refuses a network that is not equivariant on its probe
    // image, which is what this audit exists to find and report (exit 1, with where it breaks).
    ScorerOptions unprobed = m_scoring;
    unprobed.no_probe = true;
    scorer = unprobed.make();
  }
  const ScorerAudit audit = run_scorer_audit(inputs(), options, *scorer);
  if (command)
    command->finish();
  print(audit, m_json);
  return verdict_status(audit.violations());
}

int CommandLine::run_runs(const OrbitSpec& spec, Scorer& scorer, const io::Limits& limits) {
  const action::Schema action_schema = schema("runs");
  const RunsAuditOptions options{spec, m_scoring.tie_tolerance, action_tolerances(), limits,
                                 m_root};
  const RunsAudit audit = run_runs_audit(m_log, options, action_schema, scorer);
  for (const RunRecord& record : audit.flagged) {
    for (const RunProblem& problem : record.problems) {
      if (problem.check == "unreadable")
        warn(audit.log + " line " + std::to_string(record.line) + ": " + problem.message);
    }
  }
  print(audit, m_json);
  return audit.status();
}

int check_main(int argc, char** argv) {
  CLI::App app{
      "Prove or refute that canonicalization makes images invariant, and scorers and "
      "policies equivariant; check logs of runs.",
      "eq-check"};
  CommandLine command_line;
  const int parsed = command_line.take_command(argc, argv);
  command_line.add_to(app);
  return run_tool(app, parsed, argv, [&] { return command_line.run(); });
}

}  // namespace eq::app
