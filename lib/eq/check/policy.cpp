#include "eq/check/policy.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "eq/error.hpp"
#include "eq/frame_echo.hpp"
#include "eq/io/frame_writer.hpp"
#include "eq/json_limits.hpp"

namespace eq::check {
namespace {

std::string extension(io::Format format) {
  switch (format) {
    case io::Format::pnm:
      return ".pnm";
    case io::Format::pam:
      return ".pam";
    default:
      return ".png";
  }
}

std::string cache_key(const cv::Mat& image) {
  std::string key = std::to_string(image.type()) + ":" + std::to_string(image.cols) + "x" +
                    std::to_string(image.rows) + ":";
  const std::size_t row_bytes = image.cols * image.elemSize();
  for (int y = 0; y < image.rows; ++y) {
    key.append(reinterpret_cast<const char*>(image.ptr(y)), row_bytes);
  }
  return key;
}

// `image` in the policy format, for the policy.
std::string encode_for_policy(const cv::Mat& image, io::Format format, const std::string& context) {
  io::WriteOptions write;
  write.format = format;
  try {
    return io::encode(image, write);
  } catch (const Error& e) {
    throw Error("cannot give the policy " + context + " as " + io::to_string(format) + ": " +
                e.what());
  }
}

std::string instruction_variable(const PolicyCommand& command) {
  return command.instruction ? "EQ_INSTRUCTION=" + *command.instruction : "EQ_INSTRUCTION";
}

// `text`, the policy's answer on `context`, as one JSON document; `said` is what its stderr
// said, for the message.
nlohmann::ordered_json parse_action(const std::string& text, const std::string& who,
                                    const std::string& context, const std::string& said) {
  const auto begin = text.find_first_not_of(" \t\r\n");
  if (begin == std::string::npos)
    throw Error(who + " printed no action on " + context + said);
  check_json_limits(text, who + " printed an action on " + context + " that");
  nlohmann::ordered_json action = nlohmann::ordered_json::parse(text, nullptr, false);
  if (action.is_discarded()) {
    throw Error(who + " printed " + process::excerpt(text.substr(begin)) + " on " + context +
                ", which is not one JSON document" + said);
  }
  return action;
}

std::string with_stderr(const process::ProcessResult& result) {
  return process::stderr_says(result.first_error_line());
}

}  // namespace

CommandPolicy::CommandPolicy(PolicyCommand command)
    : CachingPolicy(command.cache), m_command(std::move(command)) {
  process::check_command(m_command.argv, m_command.format, m_command.timeout_seconds, "policy");
  m_uses_file = std::find(m_command.argv.begin() + 1, m_command.argv.end(), kImagePlaceholder) !=
                m_command.argv.end();
}

CommandPolicy::~CommandPolicy() {
  if (!m_temporary_dir.empty()) {
    std::error_code ignored;
    std::filesystem::remove_all(m_temporary_dir, ignored);
  }
}

const std::string& CommandPolicy::temporary_path() {
  if (m_temporary_dir.empty()) {
    const char* base = std::getenv("TMPDIR");
    std::string pattern = std::string(base && *base ? base : "/tmp") + "/eq-check.XXXXXX";
    if (!mkdtemp(pattern.data())) {
      throw Error("cannot make a temporary folder " + quote(pattern) + ": " + std::strerror(errno));
    }
    m_temporary_dir = pattern;
    m_temporary_file = m_temporary_dir + "/image" + extension(m_command.format);
  }
  return m_temporary_file;
}

nlohmann::ordered_json CachingPolicy::act(const cv::Mat& image, const std::string& context) {
  if (!m_cache_on) {
    ++m_runs;
    return run(image, context);
  }
  std::string key = cache_key(image);
  if (auto hit = m_cache.find(key); hit != m_cache.end()) {
    ++m_cache_hits;
    return hit->second;
  }
  ++m_runs;
  nlohmann::ordered_json action = run(image, context);
  m_cache.emplace(std::move(key), action);
  return action;
}

void CachingPolicy::forget() {
  m_cache.clear();
}

nlohmann::ordered_json CommandPolicy::run(const cv::Mat& image, const std::string& context) {
  std::string encoded = encode_for_policy(image, m_command.format, context);

  process::ProcessOptions options;
  options.timeout_seconds = m_command.timeout_seconds;
  options.max_output = kMaxActionBytes;
  options.environment.push_back(instruction_variable(m_command));
  std::vector<std::string> argv = m_command.argv;
  if (m_uses_file) {
    const std::string& path = temporary_path();
    std::FILE* file = std::fopen(path.c_str(), "wb");
    bool ok = file && std::fwrite(encoded.data(), 1, encoded.size(), file) == encoded.size();
    ok = file && std::fclose(file) == 0 && ok;
    if (!ok)
      throw Error("cannot write " + quote(path) + ": " + std::strerror(errno));
    std::replace(argv.begin() + 1, argv.end(), std::string(kImagePlaceholder), path);
  } else {
    options.input = std::move(encoded);
  }

  const process::ProcessResult result = process::run_process(argv, options);
  const std::string who = "the policy " + quote(process::program_name(m_command.argv));
  if (!result.succeeded()) {
    throw Error(who + " " + result.describe(options) + " on " + context + with_stderr(result));
  }
  nlohmann::ordered_json action = parse_action(result.output, who, context, with_stderr(result));
  // A process per image reads one frame: an echo, if any, says 1 (frame_echo.hpp).
  if (const std::optional<long long> echo = take_frame_echo(action, who + " on " + context)) {
    check_frame_echo(*echo, 1, who + " on " + context, who);
  }
  return action;
}

StreamPolicy::StreamPolicy(PolicyCommand command)
    : CachingPolicy(command.cache), m_command(std::move(command)) {
  process::check_command(m_command.argv, m_command.format, m_command.timeout_seconds, "policy");
  if (std::find(m_command.argv.begin() + 1, m_command.argv.end(), kImagePlaceholder) !=
      m_command.argv.end()) {
    throw UsageError("--stream gives the policy its frames on standard input: drop the \"" +
                     std::string(kImagePlaceholder) + "\" argument");
  }
}

StreamPolicy::~StreamPolicy() = default;

void StreamPolicy::finish() {
  if (m_process)
    m_process->finish();
}

nlohmann::ordered_json StreamPolicy::run(const cv::Mat& image, const std::string& context) {
  const std::string frame = encode_for_policy(image, m_command.format, context);
  const std::string who = "the policy " + quote(process::program_name(m_command.argv));
  if (!m_process) {
    process::StreamOptions options;
    options.timeout_seconds = m_command.timeout_seconds;
    options.max_line = kMaxActionBytes;
    options.environment.push_back(instruction_variable(m_command));
    m_process = std::make_unique<process::StreamProcess>(m_command.argv, options, who);
    ++m_starts;
  }
  const std::string where =
      "frame " + std::to_string(m_process->exchanges() + 1) + " (" + context + ")";
  const std::string line = m_process->exchange(frame, where);
  nlohmann::ordered_json action =
      parse_action(line, who, where, process::stderr_says(m_process->first_error_line()));
  // The stream protocol's frame echo is checked and taken out: it is not part of the action
  // (every frame has its own number, so left in it would differ between the turned copies).
  if (const std::optional<long long> echo = take_frame_echo(action, who + " on " + where)) {
    check_frame_echo(*echo, m_process->exchanges(), who + " on " + where, who);
  }
  return action;
}

}  // namespace eq::check
