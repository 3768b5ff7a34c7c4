#pragma once
// The shared front end of every eq-* tool (application layer: CLI11 is used here and in the
// other app/ sources only; their public headers do not include it).
//
// run_tool() gives all tools one behaviour: GNU-style --help and --version on stdout with
// status 0; a usage error as "eq-TOOL: message" plus "Try 'eq-TOOL --help' for more
// information." on stderr with status 2; eq::Error from the body as one "eq-TOOL: message"
// line with status 2; and a checked flush and close of stdout, so that a late write error
// (a full disk, a closed pipe) is a failure and never a silent truncation. Before parsing it
// names the tool for diagnostics.hpp and tunes the allocator for frame streams (memory.hpp).

#include <CLI/CLI.hpp>
#include <functional>

namespace eq::app {

// Sets up CLI11 for `app`, parses argv, then runs `body`, whose return value is the exit status.
// `app` must have been given its options by the caller before run_tool is called.
int run_tool(CLI::App& app, int argc, char** argv, const std::function<int()>& body);

}  // namespace eq::app
