#pragma once
// One step of a demonstration brought into the canonical frame, whatever the file format:
// the images of the step's --image keys and its action fields (eq-dataset(1)).
//
// The first image is canonicalized with the scorer (as eq-canon does: canon.hpp); every
// further image is turned by that same transform, shift included, and must have the first
// image's size (check_fits). The step document (a JSON object the format builds from the
// step's numeric fields, e.g. {"action": [7 numbers]}) is mapped by the schema with the
// record's to_canonical, the training set-up of eq-canon --records. One scorer per worker, so
// workers may call canonicalize() at once with different `worker` indices.

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "eq/action/json.hpp"
#include "eq/action/schema.hpp"
#include "eq/dataset/dataset_options.hpp"
#include "eq/record.hpp"
#include "eq/score/scorer.hpp"

namespace eq::dataset {

class StepCanonicalizer {
 public:
  // Throws eq::UsageError for bad orbit, scorer or schema options.
  StepCanonicalizer(const DatasetOptions& options, int workers);

  // Replaces images[0..] by their canonical images and returns the transform record. `names`
  // (the image keys) and `where` ("'x' record 2 step 5") name the images in messages.
  TransformRecord canonicalize(std::vector<cv::Mat>& images, const std::vector<std::string>& names,
                               int worker, const std::string& where) const;

  bool has_schema() const { return !m_schema.empty(); }
  const action::Schema& schema() const { return m_schema; }
  // The step document with its schema fields brought into the canonical frame of `record`.
  // Throws eq::Error "WHERE: ..." for a field that is missing or has the wrong shape.
  action::Json map_step(const action::Json& step, const TransformRecord& record,
                        const std::string& where) const;

 private:
  OrbitSpec m_spec;
  double m_tie_tolerance;
  action::Schema m_schema;
  std::vector<std::unique_ptr<Scorer>> m_scorers;
};

}  // namespace eq::dataset
