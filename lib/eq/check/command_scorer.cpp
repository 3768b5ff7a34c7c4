#include "eq/check/command_scorer.hpp"

#include <nlohmann/json.hpp>

#include "eq/check/policy.hpp"
#include "eq/check/subprocess.hpp"
#include "eq/error.hpp"
#include "eq/io/frame_writer.hpp"
#include "eq/json_limits.hpp"
#include "eq/scores_input.hpp"

namespace eq::check {

CommandScorer::CommandScorer(ScorerCommand command) : m_command(std::move(command)) {
  check_command(m_command.argv, m_command.format, m_command.timeout_seconds, "scorer");
}

std::string CommandScorer::name() const {
  return "command:" + m_command.argv[0];
}

std::vector<double> CommandScorer::score(const Orbit& orbit) {
  ProcessOptions options;
  options.timeout_seconds = m_command.timeout_seconds;
  options.max_output = kMaxActionBytes;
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
  options.input = std::move(stream);

  ++m_runs;
  const ProcessResult result = run_process(m_command.argv, options);
  const std::string who = "the scorer " + quote(m_command.argv[0]);
  const std::string line = result.first_error_line();
  const std::string said = line.empty() ? " (nothing on stderr)" : "; its stderr says: " + line;
  if (!result.succeeded())
    throw Error(who + " " + result.describe(options) + said);
  check_json_limits(result.output, who + " printed output that");
  nlohmann::json output = nlohmann::json::parse(result.output, nullptr, false);
  if (output.is_object() && output.contains("scores"))
    output = output["scores"];
  std::vector<double> numbers;
  bool valid = output.is_array();
  for (const auto& v : valid ? output : nlohmann::json::array()) {
    valid = valid && v.is_number();
    if (valid)
      numbers.push_back(v.get<double>());
  }
  if (!valid || static_cast<int>(numbers.size()) != orbit.size()) {
    std::string text = result.output.substr(0, 60);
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

}  // namespace eq::check
