#pragma once
// Errors of the eq-tools library.
//
// The library throws; only a tool's main (through eq::run_tool) catches, prints one line
// "eq-TOOL: message" on stderr and maps the error to an exit status (exit_status.hpp).
// Messages are whole sentences that name the bad value, without the program prefix and
// without a trailing newline.

#include <stdexcept>
#include <string>

namespace eq {

// Bad input, bad data or an I/O failure: exit status 2.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A command line that does not make sense: exit status 2, plus a "Try --help" line.
class UsageError : public Error {
 public:
  using Error::Error;
};

// Quotes a user-supplied name (a file, a group, a field) for a message: 'name'.
std::string quote(const std::string& name);

}  // namespace eq
