#include "eq/process/external_command.hpp"

#include <sstream>

#include "eq/error.hpp"

namespace eq::process {

void check_command(const std::vector<std::string>& argv, io::Format format, double timeout_seconds,
                   const std::string& what) {
  if (argv.empty())
    throw UsageError("no " + what + " command given after '--'");
  if (format != io::Format::png && format != io::Format::pnm && format != io::Format::pam) {
    throw UsageError("the " + what + " format must be png, pnm or pam, not " +
                     quote(io::to_string(format)));
  }
  if (!(timeout_seconds > 0 && timeout_seconds <= kMaxTimeoutSeconds)) {
    std::ostringstream value;
    value << timeout_seconds;
    throw UsageError("--timeout must be a number of seconds in (0, " +
                     std::to_string(static_cast<long>(kMaxTimeoutSeconds)) + "], not " +
                     quote(value.str()));
  }
}

}  // namespace eq::process
