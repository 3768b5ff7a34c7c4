#pragma once
// A scorer that is an external program (eq-check scorer -- COMMAND): the way to audit a network
// that is not built in (conventions section 3; the protocol of eq-canon --scores).
//
// For every orbit to score, the command (an argument vector, run without a shell, subprocess.hpp)
// gets the orbit's |G| element images on its stdin as one stream of concatenated frames in the
// scorer format (png, pnm or pam; default png), in element order (what `eq-orbit -g G -o FORMAT
// IMAGE` writes), and prints one JSON document on stdout: an
// array of |G| numbers in element order, or an object whose "scores" member is one (what
// eq-score writes). With `activations`, the numbers are a network's activations a_j ("the input
// looks like orientation j", read from the first frame's point of view) and become scores by
// s_i = a_{i^-1} (scores_input.hpp). A crash, a non-zero exit, a timeout, more than 1 MiB of
// output, or output that is not |G| finite numbers is an eq::Error naming the command and
// quoting the first line of its stderr.

#include <string>
#include <vector>

#include "eq/io/frame.hpp"
#include "eq/score/scorer.hpp"

namespace eq::check {

struct ScorerCommand {
  std::vector<std::string> argv;  // COMMAND [ARG...]
  double timeout_seconds = 10.0;
  bool activations = false;
  io::Format format = io::Format::png;
};

class CommandScorer : public Scorer {
 public:
  // Throws eq::UsageError for an empty command, a format other than png, pnm or pam, or a
  // timeout outside (0, 86400].
  explicit CommandScorer(ScorerCommand command);
  // "command:ARGV0".
  std::string name() const override;
  std::vector<double> score(const Orbit& orbit) override;
  int runs() const { return m_runs; }

 private:
  ScorerCommand m_command;
  int m_runs = 0;
};

}  // namespace eq::check
