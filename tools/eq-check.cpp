// eq-check: proves or refutes the properties canonicalization guarantees (conventions section 4).
//
//   eq-check canon  [options] [IMAGE...]                 the canonicalizer: invariance,
//   consistency,
//                                                        margins, ambiguous inputs
//   eq-check policy [options] [IMAGE...] -- COMMAND...   a policy's equivariance, wrapped or --raw
//   eq-check scorer [options] [IMAGE...] [-- COMMAND...] a scorer's equivariance
//   eq-check runs   [options] [LOG]                      a log of runs, record by record
// Exit status 0: no violation; 1: a violation; 2: trouble. The options are in
// lib/eq/check/command_line.hpp, the policy protocol in lib/eq/check/policy.hpp, the scorer
// protocol in lib/eq/check/command_scorer.hpp, the log format in lib/eq/check/runs_audit.hpp.
#include "eq/check/command_line.hpp"
#include "eq/cli.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "Prove or refute that canonicalization makes images invariant, and scorers and "
      "policies equivariant; check logs of runs.",
      "eq-check"};
  eq::check::CommandLine command_line;
  const int parsed = command_line.take_command(argc, argv);
  command_line.add_to(app);
  return eq::run_tool(app, parsed, argv, [&] { return command_line.run(); });
}
