#include "eq/app/fit.hpp"

#include "eq/app/run_tool.hpp"
#include "eq/app/shared_options.hpp"
#include "eq/error.hpp"
#include "eq/jsonl.hpp"
#include "eq/orbit.hpp"
#include "eq/score/fitted.hpp"

namespace eq::app {

void FitToolOptions::validate() const {
  features.validate();
  fitting.validate();
  if (model_path.empty())
    throw UsageError("--model FILE is required");
  if (max_pixels < 1)
    throw UsageError("--max-pixels must be at least 1");
  if (!inputs.records.empty() && inputs.images != "-")
    throw UsageError("give the images as INPUT or as --records FILE, not both");
}

int run_fit(const FitToolOptions& options, std::FILE* out) {
  const OrbitSpec spec = options.orbit.spec();
  options.validate();
  TrainingSet set(spec.group.order(), options.features.dimension());
  for_each_training_image(options.inputs, {static_cast<std::uint64_t>(options.max_pixels)},
                          [&](const cv::Mat& image, const std::string& label) {
                            try {
                              set.add(orbit_features(Orbit(image, spec), options.features));
                            } catch (const Error& e) {
                              throw Error(label + ": " + e.what());
                            }
                          });
  const FitResult result = fit_prior(set, options.fitting);
  FittedModel model;
  model.group = spec.group;
  model.features = options.features;
  model.weights = result.weights;
  model.training = fit_report(result, options.fitting);
  model.training["canvas"] = to_string(spec.canvas);
  write_fitted_model(model, options.model_path);
  nlohmann::json report = model.training;
  report["model"] = options.model_path;
  report["group"] = spec.group.name();
  write_json_line(report, out);
  return 0;
}

int fit_main(int argc, char** argv) {
  CLI::App app{"Fit a scorer to upright images and write its model file.", "eq-fit"};
  FitToolOptions options;
  add_orbit_options(app, options.orbit);
  app.add_option("--model", options.model_path, "write the model (JSON) to this file")
      ->type_name("FILE")
      ->required();
  CLI::Option* input =
      app.add_option("INPUT", options.inputs.images, "a folder or a frame stream (- for stdin)")
          ->type_name("");
  app.add_option("--records", options.inputs.records,
                 "read image paths from this record stream (JSON Lines; - for stdin)")
      ->type_name("FILE")
      ->excludes(input);
  app.add_option("--root", options.inputs.root, "folder the record paths are relative to")
      ->type_name("DIR")
      ->needs("--records");
  FeatureSpec& features = options.features;
  app.add_option("--thumbnail", features.thumbnail, "side of the grey thumbnail (0: none)")
      ->capture_default_str()
      ->type_name("T");
  app.add_option("--cells", features.cells, "side of the orientation histogram grid (0: none)")
      ->capture_default_str()
      ->type_name("C");
  app.add_option("--orientations", features.orientations, "orientation bins, a multiple of 8")
      ->capture_default_str()
      ->type_name("B");
  FitOptions& fitting = options.fitting;
  app.add_option("--regularization", fitting.regularization, "L2 weight lambda")
      ->capture_default_str()
      ->type_name("LAMBDA");
  app.add_option("--held-out", fitting.held_out, "fraction of the images held out")
      ->capture_default_str()
      ->type_name("FRACTION");
  app.add_option("--seed", fitting.seed, "seed of the held-out split")
      ->capture_default_str()
      ->type_name("SEED");
  app.add_option("--iterations", fitting.max_iterations, "at most this many Newton steps")
      ->capture_default_str()
      ->type_name("N");
  add_max_pixels_option(app, options.max_pixels);
  app.footer(
      "With no INPUT, or when INPUT is -, read a frame stream on standard input.\n"
      "See eq-fit(1) and eq(7).");
  return run_tool(app, argc, argv, [&] { return run_fit(options); });
}

}  // namespace eq::app
