#pragma once
// A scorer that is an external program (eq-check scorer -- COMMAND): the way to audit a network
// that is not built in (conventions section 3; the protocol of eq-canon --scores).
//
// For every orbit to score, the command (an argument vector, run without a shell,
// process/subprocess.hpp) gets the orbit's |G| element images on its stdin as one stream of
// concatenated frames in the scorer format (png, pnm or pam; default png), in element order (what
// `eq-orbit -g G -o FORMAT IMAGE` writes), and prints one JSON document on stdout: an array of |G|
// numbers in element order, or an object whose "scores" member is one (what eq-score writes). With
// `activations`, the numbers are a network's activations a_j ("the input looks like orientation j",
// read from the first frame's point of view) and become scores by s_i = a_{i^-1}
// (scores_input.hpp). A crash, a non-zero exit, a timeout, more than 1 MiB of output, or output
// that is not |G| finite numbers is an eq::Error naming the command and quoting the first line of
// its stderr.
//
// With `stream` (eq-check scorer --stream), the command is started once, at the first orbit,
// and speaks the stream protocol (process/stream_process.hpp): the orbits' frames follow each other
// on its stdin, |G| frames per orbit, and it answers each orbit with one line on its stdout (the
// same JSON document, on one line), within the timeout of the orbit's first byte. Trouble names
// the orbit's number in the stream and its frames ("orbit 3 (frames 9 to 12)"); finish() closes
// its stdin, and the command must then exit with status 0 within the timeout.

#include <memory>
#include <string>
#include <vector>

#include "eq/io/frame.hpp"
#include "eq/process/stream_process.hpp"
#include "eq/score/scorer.hpp"

namespace eq {

struct ScorerCommand {
  std::vector<std::string> argv;  // COMMAND [ARG...]
  double timeout_seconds = 10.0;
  bool activations = false;
  io::Format format = io::Format::png;
  bool stream = false;
};

class CommandScorer : public Scorer {
 public:
  // Throws eq::UsageError for an empty command, a format other than png, pnm or pam, or a
  // timeout outside (0, 86400].
  explicit CommandScorer(ScorerCommand command);
  // "command:ARGV0".
  std::string name() const override;
  std::vector<double> score(const Orbit& orbit) override;
  // Orbits scored by the command.
  int runs() const { return m_runs; }
  // Ends a stream (see above); does nothing for a one-shot scorer or one never started.
  void finish();
  // Times the command was started.
  int starts() const { return m_starts; }

 private:
  // The command's output for the orbit's frames `stream`; `said` is set to what its stderr
  // said, for messages.
  std::string ask(std::string stream, int frames, std::string& said);

  ScorerCommand m_command;
  std::unique_ptr<process::StreamProcess> m_process;
  int m_runs = 0;
  int m_starts = 0;
};

}  // namespace eq
