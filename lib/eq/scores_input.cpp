#include "eq/scores_input.hpp"

#include "eq/error.hpp"
#include "eq/score/scorer.hpp"

namespace eq {

ScoresInput::ScoresInput(const std::string& path, bool activations)
    : m_reader(path), m_activations(activations) {}

std::vector<double> ScoresInput::next(const Group& group, int frame) {
  auto doc = m_reader.next();
  if (!doc) {
    throw Error("the scores in " + m_reader.name() + " end before frame " + std::to_string(frame));
  }
  const std::string where = m_reader.name() + " line " + std::to_string(m_reader.line());
  const nlohmann::json* values = &*doc;
  if (doc->is_object() && doc->contains("scores"))
    values = &(*doc)["scores"];
  if (!values->is_array()) {
    throw Error(where + " must be an array of scores or an object with \"scores\", not " +
                doc->dump().substr(0, 80));
  }
  std::vector<double> numbers;
  for (const auto& v : *values) {
    if (!v.is_number())
      throw Error(where + " holds " + v.dump() + ", which is not a number");
    numbers.push_back(v.get<double>());
  }
  check_scores(numbers, group.order(), where);
  return m_activations ? scores_from_activations(group, numbers) : numbers;
}

std::vector<double> scores_from_activations(const Group& group,
                                            const std::vector<double>& activations) {
  std::vector<double> scores(activations.size());
  for (int i = 0; i < group.order(); ++i) {
    scores[static_cast<std::size_t>(i)] =
        activations.at(static_cast<std::size_t>(group.inverse(i)));
  }
  return scores;
}

}  // namespace eq
