#pragma once
// The fitted scorer: a linear model over image features (features.hpp), trained by eq-fit
// (fit.hpp) and stored as a small JSON file.
//
// The score of element g_i is s_i = w . phi(g_i . I), phi the features and w the weights. For
// the elements that permute the canvas, phi(g_i . I) is phi(I) permuted, so the scores of a
// turned input are exactly the scores of the input permuted and canonical images are
// byte-identical across an exact orbit.
//
// The model file (man eq(7), "The fitted model file"):
//   {"format":"eq-fitted-scorer","version":1,"group":"C4",
//    "features":{"thumbnail":12,"cells":4,"orientations":8},
//    "weights":[... dimension() numbers ...],
//    "training":{...}}            the fit's report (fit.hpp), kept as it is
// Loading is strict: every key above must be present with its type (and no other key), the
// version must be 1, the feature spec valid, the weights finite and as many as the spec's
// dimension. A model can score the orbit of any group; its weights were fitted for `group`.

#include <Eigen/Dense>
#include <nlohmann/json.hpp>
#include <string>

#include "eq/group.hpp"
#include "eq/score/features.hpp"
#include "eq/score/scorer.hpp"

namespace eq {

struct FittedModel {
  static constexpr const char* kFormat = "eq-fitted-scorer";
  static constexpr int kVersion = 1;

  Group group = Group(false, 4);
  FeatureSpec features;
  Eigen::VectorXd weights;  // features.dimension() values
  nlohmann::json training = nlohmann::json::object();
};

// The model as JSON (keys as above) and back. model_from_json throws eq::Error naming
// `source` and the bad key.
nlohmann::json to_json(const FittedModel& model);
FittedModel model_from_json(const nlohmann::json& json, const std::string& source);

// Reads a model file; throws eq::Error naming the file when it cannot be read or is not a
// valid model.
FittedModel read_fitted_model(const std::string& path);
// Writes the model atomically (io::AtomicFile): the file appears whole or not at all. The
// text is deterministic: the same model gives the same bytes.
void write_fitted_model(const FittedModel& model, const std::string& path);

class FittedScorer : public Scorer {
 public:
  // `name` is written to the records ("fitted:model.json").
  FittedScorer(FittedModel model, std::string name);
  std::string name() const override { return m_name; }
  std::vector<double> score(const Orbit& orbit) override;
  const FittedModel& model() const { return m_model; }

 private:
  FittedModel m_model;
  std::string m_name;
};

}  // namespace eq
