#pragma once
// A long-lived child process that speaks the stream protocol: input on its stdin, one answer
// line per input on its stdout (eq-check policy --stream, eq-check scorer --stream; eq-check(1)).
//
// The command is started once (as run_process() starts one: an argument vector, no shell, a
// process group of its own; subprocess.hpp) and lives until finish() or the destructor. Each
// exchange() writes one input (one frame, or the |G| frames of an orbit) to its stdin and waits
// for the next non-blank line on its stdout; blank lines (only spaces, tabs, CR) are skipped, as
// in JSON Lines. The answer's bytes must end with a newline.
//
// Trouble is an eq::Error that names `who` ("the policy 'p.py'") and the context of the exchange
// it happened in ("frame 7, 'scene.png' turned by element 3 (90 deg)"), with the first line of
// the child's stderr when it has one:
//   - no answer within timeout_seconds of the start of the exchange: the process group is killed
//     (SIGKILL) and the message says "timed out after 10 s";
//   - the child exits, is killed by a signal, or closes its stdout before answering ("exited with
//     status 3", "was killed by signal 11 (Segmentation fault)"), or stops reading its stdin;
//   - an answer line longer than max_line bytes (the group is killed);
//   - an extra line: a second non-blank line that is already there when the answer is read
//     ("printed two lines for ..."), or output that is there when the next input is due
//     ("printed ... before it was given ..."), or output after the last answer, found by
//     finish(). A second line that arrives after the next input was written is taken as the
//     next answer; the misalignment is then found at the latest at finish(), which sees one line
//     too many (unless the child also leaves out a later line).
// After an error the child is killed; the object may then only be destroyed.
// finish() closes the child's stdin and requires it to exit with status 0 within
// timeout_seconds, printing nothing more. Of stderr, the first max_error bytes are kept for
// messages; the rest is read and dropped whenever the child is waited on, so that a child that
// writes much to stderr never blocks on it for long.
// Not thread-safe. SIGPIPE is ignored during exchange() and finish().

#include <chrono>
#include <string>
#include <vector>

#include "eq/process/subprocess.hpp"

namespace eq::process {

struct StreamOptions {
  double timeout_seconds = 10.0;    // per exchange, and for the exit after finish()'s EOF; > 0
  std::size_t max_line = 1u << 20;  // bytes of one answer line
  std::size_t max_error = 4096;     // stderr bytes kept for messages
  // Environment changes, as ProcessOptions::environment.
  std::vector<std::string> environment;
};

class StreamProcess {
 public:
  // Starts `argv`. Throws eq::Error when it cannot be started ("cannot run 'x': ...").
  StreamProcess(const std::vector<std::string>& argv, StreamOptions options, std::string who);
  // Kills the process group if the child still runs, and reaps it.
  ~StreamProcess();
  StreamProcess(const StreamProcess&) = delete;
  StreamProcess& operator=(const StreamProcess&) = delete;

  // Writes `input` and returns the answer line (without its newline and surrounding
  // whitespace). `context` names the input in messages. Throws eq::Error (see above).
  std::string exchange(const std::string& input, const std::string& context);
  // Closes stdin and waits for a clean exit (see above). Throws eq::Error.
  void finish();
  // Inputs written so far (exchanges started).
  int exchanges() const { return m_exchanges; }
  // The beginning of the child's stderr, as ProcessResult::first_error_line().
  std::string first_error_line() const;

 private:
  using Clock = std::chrono::steady_clock;

  // Reads what stdout and stderr have, waiting at most until `deadline` for something to
  // happen (stdin to be writable when `want_write`); returns the poll events of stdin.
  short wait(Clock::time_point deadline, bool want_write);
  // The next non-blank complete line in m_pending, removed from it; false when there is none.
  bool take_line(std::string& line);
  // True when the child has exited (reaps it, without blocking).
  bool exited();
  // Waits until `deadline` for the child to exit; true when it has.
  bool wait_exit(Clock::time_point deadline);
  // "exited with status 3", "was killed by signal 11 (Segmentation fault)".
  std::string how_it_ended() const;
  [[noreturn]] void fail(const std::string& what);
  void kill_group();
  void close_fd(int& fd);

  std::vector<std::string> m_argv;
  StreamOptions m_options;
  std::string m_who;
  std::string m_last_context;  // of the last answered exchange
  int m_pid = -1;
  int m_in = -1;
  int m_out = -1;
  int m_err = -1;
  bool m_reaped = false;
  int m_status = 0;
  bool m_failed = false;
  int m_exchanges = 0;
  std::string m_pending;  // stdout bytes not yet taken as an answer
  std::string m_error;    // the beginning of stderr
};

}  // namespace eq::process
