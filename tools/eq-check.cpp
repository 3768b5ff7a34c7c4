// eq-check: proves or refutes the properties canonicalization guarantees (conventions section 4).
//
//   eq-check canon  [options] [IMAGE...]                 the canonicalizer: invariance,
//                                                        consistency, margins, ambiguous inputs
//   eq-check policy [options] [IMAGE...] -- COMMAND...   a policy's equivariance, wrapped or --raw
//   eq-check scorer [options] [IMAGE...] [-- COMMAND...] a scorer's equivariance
//   eq-check runs   [options] [LOG]                      a log of runs, record by record
// Exit status 0: no violation; 1: a violation; 2: trouble. The options are in
// lib/eq/app/check.cpp, the policy protocol in lib/eq/check/policy.hpp, the scorer protocol in
// lib/eq/score/command_scorer.hpp, the log format in lib/eq/check/runs_audit.hpp.
#include "eq/app/check.hpp"

int main(int argc, char** argv) {
  return eq::app::check_main(argc, argv);
}
