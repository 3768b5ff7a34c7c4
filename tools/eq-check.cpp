// eq-check: proves or refutes the properties canonicalization guarantees (conventions section 4).
//
//   eq-check canon  [options] [IMAGE...]                 the canonicalizer: invariance, consistency
//   eq-check policy [options] [IMAGE...] -- COMMAND...   a policy's equivariance, wrapped or --raw
// Exit status 0: no violation; 1: a violation; 2: trouble. The options are in
// lib/eq/check/command_line.hpp, the policy protocol in lib/eq/check/policy.hpp, eq-check(1).
#include "eq/check/command_line.hpp"
#include "eq/cli.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "Prove or refute that canonicalization makes images invariant and policies "
      "equivariant.",
      "eq-check"};
  eq::check::CommandLine command_line;
  const int parsed = command_line.take_policy_command(argc, argv);
  command_line.add_to(app);
  return eq::run_tool(app, parsed, argv, [&] { return command_line.run(); });
}
