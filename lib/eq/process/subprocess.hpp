#pragma once
// Running a command as a child process with bounded input, output and time.
//
// The command is an argument vector executed directly (fork + execvp): never through a shell,
// never a string assembled from data. Its stdin is either the given bytes (through a pipe) or
// /dev/null; its stdout is collected up to a size limit; of its stderr only the beginning is
// kept (the rest is read and dropped, so the child never blocks on a full pipe). The child leads
// a new process group: on a timeout, or when stdout passes the limit, the whole group is killed
// with SIGKILL. A child that exits without reading all of its stdin is not an error by itself.
//
// run_process() throws eq::Error only when the command cannot be started at all (fork fails,
// or execvp fails: "cannot run 'cmd': No such file or directory"); every way a started command
// can end is a value (ProcessResult), for the caller to judge.

#include <signal.h>

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace eq::process {

struct ProcessOptions {
  std::optional<std::string> input;   // bytes for stdin; none = /dev/null
  double timeout_seconds = 10.0;      // wall-clock limit, > 0
  std::size_t max_output = 1u << 20;  // stdout bytes kept; one byte more kills the child
  std::size_t max_error = 4096;       // stderr bytes kept
  // Environment changes: "NAME=value" sets NAME, a bare "NAME" removes it. Everything else is
  // inherited.
  std::vector<std::string> environment;
};

struct ProcessResult {
  enum class End {
    exited,        // exit status in `code`
    signalled,     // killed by signal `code` (not by us)
    timed_out,     // killed by us after timeout_seconds
    output_limit,  // killed by us: stdout passed max_output
  };
  End end = End::exited;
  int code = 0;
  std::string output;  // stdout (at most max_output bytes)
  std::string error;   // the beginning of stderr (at most max_error bytes)
  double seconds = 0.0;

  bool succeeded() const { return end == End::exited && code == 0; }
  // The first non-empty line of `error`, trimmed, control bytes shown as '?'; empty when there
  // is none.
  std::string first_error_line() const;
  // "exited with status 3", "was killed by signal 11 (Segmentation fault)", "timed out after
  // 10 s", "printed more than 1048576 bytes": the way it ended, for messages.
  std::string describe(const ProcessOptions& options) const;
};

// Runs `argv` (argv[0] is looked up in PATH as execvp does). `argv` must not be empty.
ProcessResult run_process(const std::vector<std::string>& argv, const ProcessOptions& options);

// A short printable excerpt of untrusted output, for a message: at most 60 bytes, trailing
// whitespace removed, bytes outside printable ASCII shown as '?', in double quotes.
std::string excerpt(std::string text);

// "; its stderr says: LINE", or " (nothing on stderr)" when `first_line` is empty: the end of
// a message about a child.
std::string stderr_says(const std::string& first_line);

// The program `argv` runs, for messages: argv[0], and when argv[0] is an interpreter (python*,
// sh, bash, dash, zsh, perl, ruby, node, Rscript, julia, lua, env) also the script it runs,
// its first argument that is not an option ("/usr/bin/python3 policy.py"; python's -W and -X
// take a value), or the module of "-m NAME"; after "-c" or "-e" (code on the command line)
// argv[0] alone; env names the program it runs, past NAME=VALUE ("env python3 p.py"). `argv`
// must not be empty.
std::string program_name(const std::vector<std::string>& argv);

// The pieces run_process() is made of, for a child that lives longer (stream_process.hpp).

// A started child: it leads its own process group; the parent's ends of its pipes are
// close-on-exec and non-blocking. `in` is -1 when its stdin is /dev/null.
struct ChildPipes {
  int pid = -1;
  int in = -1;
  int out = -1;
  int err = -1;
};

// Starts `argv` with the environment changes of ProcessOptions::environment, stdin a pipe
// (`pipe_stdin`) or /dev/null. Throws eq::Error when it cannot be started ("cannot run 'cmd':
// No such file or directory"); the caller owns the pipes and must reap the child.
ChildPipes start_child(const std::vector<std::string>& argv,
                       const std::vector<std::string>& environment, bool pipe_stdin);

// Appends what the non-blocking `fd` has now to `sink`, keeping at most `keep` bytes of it (the
// rest is read and dropped, and sets `overflow`). False at end of file or on a read error.
bool drain_available(int fd, std::string& sink, std::size_t keep, bool& overflow);

// Ignores SIGPIPE while it lives, so that a child that stops reading its stdin makes our write
// fail with EPIPE instead of killing us.
class IgnoreSigpipe {
 public:
  IgnoreSigpipe();
  ~IgnoreSigpipe();
  IgnoreSigpipe(const IgnoreSigpipe&) = delete;
  IgnoreSigpipe& operator=(const IgnoreSigpipe&) = delete;

 private:
  struct ::sigaction m_saved {};
};

}  // namespace eq::process
