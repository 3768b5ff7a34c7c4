#pragma once
// eq-check (eq-check(1)): proves or refutes the properties canonicalization guarantees
// (conventions section 4): `canon` the canonicalizer, `policy` a policy command wrapped or
// --raw, `scorer` a scorer, `runs` a log of runs. The audits are check/'s; this is their
// command line: the options of each check, validated before the first image is read, and the
// run of the chosen one. Exit status 0: no violation; 1: a violation; 2: trouble.

namespace eq::app {

// The eq-check command: parses argv and runs (app/run_tool.hpp).
int check_main(int argc, char** argv);

}  // namespace eq::app
