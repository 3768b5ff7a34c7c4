#pragma once
// Scorers: one score per orbit element, s_i = score(g_i . I) (conventions section 3).
//
// A scorer sees the whole orbit, so that it can score every element in one pass (a batched
// network) or derive every element's score from the input once (the built-in moments scorer,
// whose scores of exact elements are permuted exactly, not recomputed). Higher is better; the
// canonicalizer takes the argmax. Scores must be finite.

#include <memory>
#include <string>
#include <vector>

#include "eq/orbit.hpp"
#include "eq/score/network_settings.hpp"

namespace eq {

class Scorer {
 public:
  virtual ~Scorer() = default;
  // The name written to transform records ("moments").
  virtual std::string name() const = 0;
  // One finite score per element of `orbit`, in element order. Throws eq::Error.
  virtual std::vector<double> score(const Orbit& orbit) = 0;
  // The smallest tie tolerance that makes sense for `scores` (from this scorer's last score()):
  // scores closer than this are equal within the scorer's own arithmetic. 0 for the exact
  // built-in scorers; a float network's is relative to the scores' scale (eq/score/onnx.hpp).
  virtual double tie_floor(const std::vector<double>& scores) const {
    (void)scores;
    return 0.0;
  }
};

// The scorer a -m argument names, networks set up as `settings` says. Throws eq::UsageError for
// an unknown name, with the list.
std::unique_ptr<Scorer> make_scorer(const std::string& spec, const NetworkSettings& settings = {});

// The names make_scorer knows, each with a one-line description, for --list-scorers.
std::vector<std::pair<std::string, std::string>> scorer_catalogue();

// Throws eq::Error unless `scores` has one finite value per element of `orbit_size`.
void check_scores(const std::vector<double>& scores, int orbit_size, const std::string& source);

}  // namespace eq
