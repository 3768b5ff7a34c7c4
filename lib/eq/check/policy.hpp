#pragma once
// A policy under test: something that maps one image to one JSON action. Policy is the
// interface the audits use (tests give it fakes); CommandPolicy runs an external command.
//
// The policy protocol (eq-check policy; man eq-check(1)):
//   - The command is an argument vector, run directly with fork + execvp: never through a
//     shell, never a command line assembled from data. Quoting is the caller's shell's business.
//   - It receives one image per run. By default the image is its stdin, encoded in the policy
//     format (png unless --policy-format says pnm or pam). If an argument is exactly "{}", it is
//     replaced by the path of a temporary file holding the image (with a matching extension),
//     and stdin is /dev/null. The file is removed after the run.
//   - The instruction, when one is given, is in the environment variable EQ_INSTRUCTION;
//     otherwise EQ_INSTRUCTION is removed from the policy's environment.
//   - The policy prints exactly one JSON document (its action) on stdout and exits with status 0.
//     Its stdout is read up to 1 MiB; it runs at most the timeout (default 10 s); its process
//     group is killed with SIGKILL when it runs longer or prints more.
//   - A crash (a signal), a non-zero exit, a timeout, too much output, or output that is not one
//     JSON document is trouble: CommandPolicy::act() throws eq::Error naming the case (the image
//     and the element) and quoting the first line of the policy's stderr. Its stderr is otherwise
//     discarded.
//   - The policy is assumed deterministic: within the orbit of one input image, an image it was
//     already given (the same size, type and bytes) is answered from memory, unless caching is
//     turned off (--no-cache). For an exact group every canonical image of an orbit is the same,
//     so the wrapped policy then runs once per input image.
// Pixel coordinates in the action are those of the image the policy was given.

#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "eq/io/frame.hpp"
#include "eq/process/external_command.hpp"
#include "eq/process/stream_process.hpp"
#include "eq/process/subprocess.hpp"

namespace eq::check {

struct PolicyCommand {
  std::vector<std::string> argv;  // COMMAND [ARG...]
  io::Format format = io::Format::png;
  double timeout_seconds = 10.0;
  std::optional<std::string> instruction;
  bool cache = true;
};

// The argument that stands for the image file.
inline constexpr const char* kImagePlaceholder = "{}";
inline constexpr std::size_t kMaxActionBytes = process::kMaxAnswerBytes;

class Policy {
 public:
  virtual ~Policy() = default;
  // The policy's action for `image` (RGB order in memory), in the image's pixel frame.
  // `context` names the case for messages ("'scene.png' turned by element 3 (270 deg)").
  // Throws eq::Error naming the context when there is no action.
  virtual nlohmann::ordered_json act(const cv::Mat& image, const std::string& context) = 0;
  // Drops remembered answers (called between input images, to bound memory by one orbit).
  virtual void forget() {}
  virtual int runs() const = 0;                 // times the policy was run
  virtual int cache_hits() const { return 0; }  // answers given from memory
};

// The cache of the protocol: answers by image content (type, size and bytes) within one orbit,
// around run(), which derived classes define. With `cache` false every act() is a run().
class CachingPolicy : public Policy {
 public:
  nlohmann::ordered_json act(const cv::Mat& image, const std::string& context) override;
  void forget() override;
  int runs() const override { return m_runs; }
  int cache_hits() const override { return m_cache_hits; }

 protected:
  explicit CachingPolicy(bool cache) : m_cache_on(cache) {}
  // Asks the policy itself; counted in runs().
  virtual nlohmann::ordered_json run(const cv::Mat& image, const std::string& context) = 0;

 private:
  bool m_cache_on;
  int m_runs = 0;
  int m_cache_hits = 0;
  std::map<std::string, nlohmann::ordered_json> m_cache;
};

class CommandPolicy : public CachingPolicy {
 public:
  // Throws eq::UsageError for an empty command, a format the protocol does not carry, or a
  // timeout outside (0, kMaxTimeoutSeconds].
  explicit CommandPolicy(PolicyCommand command);
  ~CommandPolicy() override;
  CommandPolicy(const CommandPolicy&) = delete;
  CommandPolicy& operator=(const CommandPolicy&) = delete;

  const PolicyCommand& command() const { return m_command; }

 private:
  // One run of the command (the protocol above).
  nlohmann::ordered_json run(const cv::Mat& image, const std::string& context) override;
  const std::string& temporary_path();

  PolicyCommand m_command;
  bool m_uses_file = false;
  std::string m_temporary_dir;
  std::string m_temporary_file;
};

// A persistent policy (eq-check policy --stream): the command is started once, at the first
// image it is given, and speaks the stream protocol (process/stream_process.hpp): every image it is
// given is one frame on its stdin, in the policy format, one after another, and its answer is
// one JSON document on one line of its stdout. EQ_INSTRUCTION is set (or removed) as for
// CommandPolicy, once for the whole run. timeout_seconds bounds each frame's answer and the
// exit at the end. The cache works as for CommandPolicy: a remembered image is not sent again.
// Trouble (a timeout, a crash, an extra or missing line, a line that is not one JSON document)
// is an eq::Error naming the frame's number in the stream and the context ("frame 7 ('x.png'
// turned by element 3 (270 deg))"); the process group is then killed. finish() ends the
// stream: the command's stdin is closed and it must exit with status 0 within the timeout.
// The destructor kills a command that was not finished.
class StreamPolicy : public CachingPolicy {
 public:
  // Throws eq::UsageError as CommandPolicy does, and for a "{}" argument (the frames are on
  // stdin).
  explicit StreamPolicy(PolicyCommand command);
  ~StreamPolicy() override;
  StreamPolicy(const StreamPolicy&) = delete;
  StreamPolicy& operator=(const StreamPolicy&) = delete;

  // Closes the stream (see above); does nothing when the command was never started.
  void finish();
  // Times the command was started: 0 before the first image, then 1.
  int starts() const { return m_starts; }

 private:
  nlohmann::ordered_json run(const cv::Mat& image, const std::string& context) override;

  PolicyCommand m_command;
  std::unique_ptr<process::StreamProcess> m_process;
  int m_starts = 0;
};

}  // namespace eq::check
