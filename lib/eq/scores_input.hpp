#pragma once
// Scores computed by another program, read by eq-canon --scores (conventions section 3).
//
// One JSON document per line, one line per input frame: an array of |G| numbers in element
// order, or an object with a "scores" array (what eq-score writes). With `activations`, the
// numbers are a network's per-orientation activations a_j ("the input looks like orientation
// j", an escnn regular field pooled to |G| values) and become scores by s_i = a_{i^-1}.

#include <string>
#include <vector>

#include "eq/group.hpp"
#include "eq/jsonl.hpp"

namespace eq {

class ScoresInput {
 public:
  ScoresInput(const std::string& path, bool activations);
  // The scores of the next frame; throws eq::Error when the input has none left or a line is
  // not |G| finite numbers.
  std::vector<double> next(const Group& group, int frame);
  std::string source_name() const { return m_reader.name(); }

 private:
  JsonLinesReader m_reader;
  bool m_activations;
};

// s_i = a_{i^-1} (see above).
std::vector<double> scores_from_activations(const Group& group,
                                            const std::vector<double>& activations);

}  // namespace eq
