// eq-fit: fit the fitted scorer from images assumed upright (the canonicalization prior of
// Mondal et al. 2023) and write its model file, for eq-score, eq-canon and eq-check -m
// fitted:MODEL. The fit's report goes to standard output as one JSON line.
#include "eq/cli.hpp"
#include "eq/error.hpp"
#include "eq/jsonl.hpp"
#include "eq/score/features.hpp"
#include "eq/score/fit.hpp"
#include "eq/score/fit_inputs.hpp"
#include "eq/score/fitted.hpp"
#include "eq/tool_options.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Fit a scorer to upright images and write its model file.", "eq-fit"};
  eq::OrbitOptions orbit;
  eq::FeatureSpec features;
  eq::FitOptions fitting;
  eq::FitInputs inputs;
  std::string model_path;
  long long max_pixels = static_cast<long long>(eq::io::Limits{}.max_pixels);
  orbit.add_to(app);
  app.add_option("--model", model_path, "write the model (JSON) to this file")->required();
  app.add_option("--records", inputs.records, "read image paths from this JSON Lines file")
      ->excludes(
          app.add_option("INPUT", inputs.images, "a folder or a frame stream (- for stdin)"));
  app.add_option("--root", inputs.root, "folder the record paths are relative to")
      ->needs("--records");
  app.add_option("--thumbnail", features.thumbnail, "side of the grey thumbnail (0: none)")
      ->capture_default_str();
  app.add_option("--cells", features.cells, "side of the orientation histogram grid (0: none)")
      ->capture_default_str();
  app.add_option("--orientations", features.orientations, "orientation bins, a multiple of 8")
      ->capture_default_str();
  app.add_option("--regularization", fitting.regularization, "L2 weight lambda")
      ->capture_default_str();
  app.add_option("--held-out", fitting.held_out, "fraction of the images held out")
      ->capture_default_str();
  app.add_option("--seed", fitting.seed, "seed of the held-out split")->capture_default_str();
  app.add_option("--iterations", fitting.max_iterations, "at most this many Newton steps")
      ->capture_default_str();
  app.add_option("--max-pixels", max_pixels, "refuse frames of more pixels")->capture_default_str();
  app.footer(
      "With no INPUT, or when INPUT is -, read a frame stream on standard input.\n"
      "See eq-fit(1) and eq(7).");

  return eq::run_tool(app, argc, argv, [&] {
    const eq::OrbitSpec spec = orbit.spec();
    features.validate();
    fitting.validate();
    if (max_pixels < 1)
      throw eq::UsageError("--max-pixels must be at least 1");
    if (inputs.records == "-" && inputs.images == "-" && app.count("INPUT"))
      throw eq::UsageError("the records and the images cannot both come from standard input");

    eq::TrainingSet set(spec.group.order(), features.dimension());
    eq::for_each_training_image(inputs, {static_cast<std::uint64_t>(max_pixels)},
                                [&](const cv::Mat& image, const std::string& label) {
                                  try {
                                    set.add(eq::orbit_features(eq::Orbit(image, spec), features));
                                  } catch (const eq::Error& e) {
                                    throw eq::Error(label + ": " + e.what());
                                  }
                                });
    const eq::FitResult result = eq::fit_prior(set, fitting);
    eq::FittedModel model;
    model.group = spec.group;
    model.features = features;
    model.weights = result.weights;
    model.training = eq::fit_report(result, fitting);
    model.training["canvas"] = eq::to_string(spec.canvas);
    eq::write_fitted_model(model, model_path);
    nlohmann::json report = model.training;
    report["model"] = model_path;
    report["group"] = spec.group.name();
    eq::write_json_line(report);
    return 0;
  });
}
