#pragma once
// The shared front end of every eq-* tool.
//
// run_tool() gives all tools one behaviour: GNU-style --help and --version on stdout with
// status 0; a usage error as "eq-TOOL: message" plus "Try 'eq-TOOL --help' for more
// information." on stderr with status 2; eq::Error from the body as one "eq-TOOL: message"
// line with status 2; and a checked flush and close of stdout, so that a late write error
// (a full disk, a closed pipe) is a failure and never a silent truncation. Before parsing it
// tunes the allocator for frame streams (memory.hpp).

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

namespace eq {

// The running tool's name ("eq-canon"), as set by run_tool(); used by diagnostics.
const std::string& program_name();

// Prints "eq-TOOL: message" on stderr.
void warn(const std::string& message);

// Sets up CLI11 for `app`, parses argv, then runs `body`, whose return value is the exit status.
// `app` must have been given its options by the caller before run_tool is called.
int run_tool(CLI::App& app, int argc, char** argv, const std::function<int()>& body);

// The list of names for a closed set, and a "did you mean" suggestion for a misspelt one.
std::string did_you_mean(const std::string& given, const std::vector<std::string>& known);

}  // namespace eq
