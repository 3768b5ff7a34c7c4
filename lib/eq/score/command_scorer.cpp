#include "eq/score/command_scorer.hpp"

#include <nlohmann/json.hpp>

#include "eq/error.hpp"
#include "eq/io/frame_writer.hpp"
#include "eq/json_limits.hpp"
#include "eq/process/external_command.hpp"
#include "eq/process/subprocess.hpp"
#include "eq/scores_input.hpp"

namespace eq {

CommandScorer::CommandScorer(ScorerCommand command) : m_command(std::move(command)) {
  process::check_command(m_command.argv, m_command.format, m_command.timeout_seconds, "scorer");
}

std::string CommandScorer::name() const {
  return "command:" + m_command.argv[0];
}

void CommandScorer::finish() {
  if (m_process)
    m_process->finish();
}

std::string CommandScorer::ask(std::string stream, int frames, std::string& said) {
  const std::string who = "the scorer " + quote(process::program_name(m_command.argv));
  ++m_runs;
  if (m_command.stream) {
    if (!m_process) {
      process::StreamOptions options;
      options.timeout_seconds = m_command.timeout_seconds;
      options.max_line = process::kMaxAnswerBytes;
      m_process = std::make_unique<process::StreamProcess>(m_command.argv, options, who);
      ++m_starts;
    }
    const int first = m_process->exchanges() * frames + 1;
    const std::string line = m_process->exchange(
        stream, "orbit " + std::to_string(m_process->exchanges() + 1) + " (frames " +
                    std::to_string(first) + " to " + std::to_string(first + frames - 1) + ")");
    said = process::stderr_says(m_process->first_error_line());
    return line;
  }
  process::ProcessOptions options;
  options.timeout_seconds = m_command.timeout_seconds;
  options.max_output = process::kMaxAnswerBytes;
  options.input = std::move(stream);
  ++m_starts;
  const process::ProcessResult result = process::run_process(m_command.argv, options);
  said = process::stderr_says(result.first_error_line());
  if (!result.succeeded())
    throw Error(who + " " + result.describe(options) + said);
  return result.output;
}

std::vector<double> CommandScorer::score(const Orbit& orbit) {
  io::WriteOptions write;
  write.format = m_command.format;
  std::string stream;
  for (int i = 0; i < orbit.size(); ++i) {
    try {
      stream += io::encode(orbit.element(i), write);
    } catch (const Error& e) {
      throw Error("cannot give the scorer an orbit element as " + io::to_string(write.format) +
                  ": " + e.what());
    }
  }
  std::string said;
  const std::string output = ask(std::move(stream), orbit.size(), said);
  const std::string who = "the scorer " + quote(process::program_name(m_command.argv));
  check_json_limits(output, who + " printed output that");
  nlohmann::json parsed = nlohmann::json::parse(output, nullptr, false);
  if (parsed.is_object() && parsed.contains("scores"))
    parsed = parsed["scores"];
  std::vector<double> numbers;
  bool valid = parsed.is_array();
  for (const auto& v : valid ? parsed : nlohmann::json::array()) {
    valid = valid && v.is_number();
    if (valid)
      numbers.push_back(v.get<double>());
  }
  if (!valid || static_cast<int>(numbers.size()) != orbit.size()) {
    std::string text = output.substr(0, 60);
    text.erase(text.find_last_not_of(" \t\r\n") + 1);
    for (char& c : text)
      c = (c >= 32 && c < 127) ? c : '?';
    throw Error(who + " printed \"" + text + "\", which is not " + std::to_string(orbit.size()) +
                " numbers (a JSON array, or an object with \"scores\")" + said);
  }
  if (m_command.activations)
    numbers = scores_from_activations(orbit.group(), numbers);
  check_scores(numbers, orbit.size(), who);
  return numbers;
}

}  // namespace eq
