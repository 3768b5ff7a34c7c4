#include "eq/check/command_line.hpp"

#include <iostream>

#include "eq/action/schema.hpp"
#include "eq/check/canon_audit.hpp"
#include "eq/check/policy_audit.hpp"
#include "eq/check/report.hpp"
#include "eq/cli.hpp"
#include "eq/error.hpp"
#include "eq/jsonl.hpp"

namespace eq::check {

int CommandLine::take_policy_command(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) != "policy")
    return argc;
  for (int i = 2; i < argc; ++i) {
    if (std::string(argv[i]) == "--") {
      m_command.assign(argv + i + 1, argv + argc);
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
  m_policy->footer(
      "The policy: -- COMMAND [ARG...] after the images, run without a shell; one image on its "
      "stdin (or in the file an ARG \"{}\" names), one JSON action on its stdout. See "
      "eq-check(1).");
  for (CLI::App* sub : {m_canon, m_policy}) {
    m_orbit.add_to(*sub);
    m_scoring.add_to(*sub);
    sub->add_option("--max-pixels", m_max_pixels, "refuse frames of more pixels")
        ->capture_default_str();
    sub->add_flag("--json", m_json, "print one JSON document instead of the table");
    sub->add_option("IMAGE", m_images, "input images or frame streams (- for stdin)");
  }
  m_canon
      ->add_option("--tolerance", m_image_tolerance,
                   "mean absolute difference allowed between canonical images of an "
                   "interpolated orbit")
      ->capture_default_str();
  m_policy->add_option("-s,--schema", m_schema, "action schema: a file or inline JSON")
      ->type_name("SCHEMA");
  // One value per -f, so that the images after it are not taken for fields.
  m_policy->add_option("-f,--field", m_fields, "a schema field POINTER=TYPE[,key=value...]")
      ->type_name("SPEC")
      ->allow_extra_args(false);
  m_policy->add_flag("--raw", m_raw, "check the policy itself, without canonicalization");
  m_pixel_option = m_policy->add_option(
      "--tolerance", m_pixel_tolerance,
      "pixel tolerance (default 1e-6 for exact orbits, 1.0 for interpolated ones)");
  m_policy->add_option("--angle-tolerance", m_angle_tolerance, "angle tolerance in radians")
      ->capture_default_str();
  m_policy->add_option("--timeout", m_timeout, "seconds one policy run may take")
      ->capture_default_str();
  m_policy
      ->add_option("--policy-format", m_policy_format,
                   "image format the policy reads: png, pnm or pam")
      ->capture_default_str();
  m_instruction_option =
      m_policy->add_option("--instruction", m_instruction, "given to the policy as EQ_INSTRUCTION");
  m_policy->add_flag("--no-cache", m_no_cache,
                     "run the policy again on an image it has already answered");
}

int CommandLine::run() {
  if (!m_canon->parsed() && !m_policy->parsed()) {
    if (m_not_a_check.empty())
      throw UsageError("name a check: canon or policy");
    throw UsageError("unknown check " + quote(m_not_a_check[0]) +
                     did_you_mean(m_not_a_check[0], {"canon", "policy"}) +
                     "; known: canon, policy");
  }
  if (m_scoring.list) {
    ScorerOptions::print_list();
    return kExitSuccess;
  }
  if (m_images.empty())
    m_images.push_back("-");
  const OrbitSpec spec = m_orbit.spec();
  const auto scorer = m_scoring.make();
  if (m_max_pixels < 1)
    throw UsageError("--max-pixels must be at least 1");
  const io::Limits limits{static_cast<std::uint64_t>(m_max_pixels)};
  return m_canon->parsed() ? run_canon(spec, *scorer, limits) : run_policy(spec, *scorer, limits);
}

int CommandLine::run_canon(const OrbitSpec& spec, Scorer& scorer, const io::Limits& limits) {
  check_tolerance(m_image_tolerance, "--tolerance");
  const CanonAuditOptions options{spec, m_scoring.tie_tolerance, m_image_tolerance, limits};
  const CanonAudit audit = run_canon_audit(m_images, options, scorer);
  if (m_json) {
    write_json_line(to_json(audit));
  } else {
    print_report(audit, std::cout);
  }
  return verdict_status(audit.violations());
}

int CommandLine::run_policy(const OrbitSpec& spec, Scorer& scorer, const io::Limits& limits) {
  if (m_command.empty()) {
    throw UsageError(
        "the policy check needs a policy command after the images: -- COMMAND [ARG...]");
  }
  action::Schema schema;
  if (!m_schema.empty())
    schema = action::Schema::from_argument(m_schema);
  if (!m_fields.empty())
    schema.append(action::Schema::from_shorthands(m_fields));
  if (schema.empty())
    throw UsageError("the policy check needs an action schema: -s SCHEMA or -f POINTER=TYPE");
  Tolerances tolerances;
  if (m_pixel_option->count() > 0) {
    check_tolerance(m_pixel_tolerance, "--tolerance");
    tolerances.pixels = m_pixel_tolerance;
  }
  check_tolerance(m_angle_tolerance, "--angle-tolerance");
  tolerances.angle_radians = m_angle_tolerance;

  PolicyCommand command;
  command.argv = m_command;
  command.format = io::parse_format(m_policy_format);
  command.timeout_seconds = m_timeout;
  if (m_instruction_option->count() > 0)
    command.instruction = m_instruction;
  command.cache = !m_no_cache;
  CommandPolicy policy(command);

  const PolicyAuditOptions options{spec, m_scoring.tie_tolerance, m_raw, tolerances, limits};
  const PolicyAudit audit = run_policy_audit(m_images, options, schema, policy, scorer);
  if (m_json) {
    write_json_line(to_json(audit));
  } else {
    print_report(audit, std::cout);
  }
  return verdict_status(audit.violations());
}

}  // namespace eq::check
