#pragma once
// How every eq-* tool speaks on standard error, for the library and the tools alike.
//
// Messages are one line, "eq-TOOL: message" (man eq(7), Diagnostics). The tool's name is set
// once, by the application layer before it parses the command line (app/run_tool.hpp); before
// that it is "eq".

#include <string>
#include <vector>

namespace eq {

// The running tool's name ("eq-canon").
const std::string& program_name();
void set_program_name(const std::string& name);

// Prints "eq-TOOL: message" on stderr.
void warn(const std::string& message);

// A " (did you mean 'NAME'?)" suffix naming the entry of `known` closest to `given` (at most
// two edits away), or "" when none is that close: for messages about a misspelt name.
std::string did_you_mean(const std::string& given, const std::vector<std::string>& known);

}  // namespace eq
