#pragma once
// The commands of external programs eq-tools runs once per image or per orbit: a policy
// (check/policy.hpp) or a scorer (score/command_scorer.hpp). Both are argument vectors run
// without a shell (subprocess.hpp), fed frames in one of the formats below on their stdin, and
// answer one JSON document of at most kMaxAnswerBytes within their timeout.

#include <cstddef>
#include <string>
#include <vector>

#include "eq/io/frame.hpp"

namespace eq::process {

// The largest answer (stdout, or one stream line) read from an external command.
inline constexpr std::size_t kMaxAnswerBytes = 1u << 20;
inline constexpr double kMaxTimeoutSeconds = 86400.0;

// Checks an external command (`what`: "policy" or "scorer"): throws eq::UsageError for an
// empty argv, a frame format other than png, pnm or pam, or a timeout outside
// (0, kMaxTimeoutSeconds], naming the bad value.
void check_command(const std::vector<std::string>& argv, io::Format format, double timeout_seconds,
                   const std::string& what);

}  // namespace eq::process
