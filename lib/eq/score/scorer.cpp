#include "eq/score/scorer.hpp"

#include <cmath>

#include "eq/diagnostics.hpp"
#include "eq/error.hpp"
#include "eq/score/fitted.hpp"
#include "eq/score/moments.hpp"
#include "eq/score/onnx.hpp"

namespace eq {

std::vector<std::pair<std::string, std::string>> scorer_catalogue() {
  return {
      {"moments", "direction of the first intensity moment (built in, exact, the default)"},
      {"fitted:MODEL", "linear model over image features, fitted by eq-fit (see eq-fit(1))"},
      {"onnx:MODEL.onnx[:PRE.json]",
       "an ONNX network run by OpenCV's dnn module, pre-processing in PRE.json (see eq(7))"},
      {"torchscript:MODEL.pt[:PRE.json]",
       "a TorchScript network run by libtorch, pre-processing in PRE.json (see eq(7))"},
  };
}

std::unique_ptr<Scorer> make_scorer(const std::string& spec, const NetworkSettings& settings) {
  if (spec == "moments")
    return std::make_unique<MomentsScorer>();
  if (spec.rfind("fitted:", 0) == 0)
    return std::make_unique<FittedScorer>(read_fitted_model(spec.substr(7)), spec);
  if (spec.rfind("onnx:", 0) == 0)
    return make_onnx_scorer(spec.substr(5), settings);
  if (spec.rfind("torchscript:", 0) == 0)
    return make_torchscript_scorer(spec.substr(12), settings);
  std::vector<std::string> names;
  std::string list;
  for (const auto& [name, description] : scorer_catalogue()) {
    names.push_back(name);
    list += (list.empty() ? "" : ", ") + name;
  }
  throw UsageError("unknown scorer " + quote(spec) + did_you_mean(spec, names) +
                   "; known: " + list);
}

void check_scores(const std::vector<double>& scores, int orbit_size, const std::string& source) {
  if (static_cast<int>(scores.size()) != orbit_size) {
    throw Error(source + " gave " + std::to_string(scores.size()) + " scores for an orbit of " +
                std::to_string(orbit_size) + " elements");
  }
  for (std::size_t i = 0; i < scores.size(); ++i) {
    if (!std::isfinite(scores[i])) {
      throw Error(source + " gave a score that is not a finite number for element " +
                  std::to_string(i));
    }
  }
}

}  // namespace eq
