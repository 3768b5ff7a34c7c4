#include "eq/app/fit.hpp"

#include "eq/app/run_tool.hpp"
#include "eq/app/shared_options.hpp"
#include "eq/error.hpp"
#include "eq/jsonl.hpp"
#include "eq/orbit.hpp"
#include "eq/score/fitted.hpp"

namespace eq::app {

void FitToolOptions::validate() const {
  if (model_path.empty())
    throw UsageError("--model FILE is required");
  if (!network.empty()) {
    parse_network_kind(network);
    if (!linear_options_given.empty()) {
      throw UsageError(linear_options_given.front() +
                       " is an option of the linear model; a network (--network " + network +
                       ") does not take it (eq-fit(1))");
    }
    net.validate();
  } else {
    if (!network_options_given.empty()) {
      throw UsageError(network_options_given.front() +
                       " is an option of the networks: give --network gcnn or refcnn too");
    }
    features.validate();
    fitting.validate();
  }
  if (max_pixels < 1)
    throw UsageError("--max-pixels must be at least 1");
  if (!inputs.records.empty() && inputs.images != "-")
    throw UsageError("give the images as INPUT or as --records FILE, not both");
  const io::DatasetSelection& dataset = inputs.dataset;
  if (dataset.format.empty()) {
    if (!dataset.key.empty())
      throw UsageError("-i KEY names the images of a dataset: give --dataset hdf5 or rlds too");
    if (every_given)
      throw UsageError("--every N takes steps of a dataset: give --dataset hdf5 or rlds too");
    return;
  }
  const std::string what = "--dataset " + dataset.format;
  if (!inputs.records.empty())
    throw UsageError(what + " reads its FILEs, not --records");
  if (dataset.key.empty()) {
    throw UsageError(what + " needs -i KEY: " +
                     (dataset.format == "hdf5" ? "the image dataset of each demo, such as "
                                                 "obs/agentview_rgb"
                                               : "the image feature, such as "
                                                 "steps/observation/image"));
  }
  if (dataset.files.empty())
    throw UsageError(what + " needs its " + (dataset.format == "hdf5" ? "FILEs" : "SHARDs") +
                     " (standard input is not read)");
  if (dataset.every < 1)
    throw UsageError("--every must be at least 1, not " + std::to_string(dataset.every));
}

int run_fit(const FitToolOptions& options, std::FILE* out) {
  const OrbitSpec spec = options.orbit.spec();
  options.validate();
  if (!options.network.empty()) {
    NetworkFitOptions net = options.net;
    net.kind = parse_network_kind(options.network);
    const std::string pre = options.preprocessing_path.empty()
                                ? default_preprocessing_path(options.model_path)
                                : options.preprocessing_path;
    write_json_line(fit_network(options.inputs, {static_cast<std::uint64_t>(options.max_pixels)},
                                spec, net, options.model_path, pre),
                    out);
    return 0;
  }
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
  app.add_option("--model", options.model_path,
                 "write the model to this file (JSON; a network: TorchScript, MODEL.pt)")
      ->type_name("FILE")
      ->required();
  std::vector<std::string> input_paths;
  CLI::Option* input = app.add_option("INPUT", input_paths,
                                      "a folder or a frame stream (- for stdin); with --dataset, "
                                      "the HDF5 files or RLDS shards")
                           ->type_name("");
  app.add_option("--records", options.inputs.records,
                 "read image paths from this record stream (JSON Lines; - for stdin)")
      ->type_name("FILE")
      ->excludes(input);
  app.add_option("--root", options.inputs.root, "folder the record paths are relative to")
      ->type_name("DIR")
      ->needs("--records");
  io::DatasetSelection& dataset = options.inputs.dataset;
  app.add_option("--dataset", dataset.format,
                 "read the images of a dataset in its own format: hdf5 (LIBERO, robomimic) or "
                 "rlds (TFRecord shards)")
      ->check(CLI::IsMember({"hdf5", "rlds"}))
      ->type_name("FORMAT");
  app.add_option("-i,--image", dataset.key,
                 "the dataset's image: below each demo (obs/agentview_rgb) or the feature "
                 "(steps/observation/image)")
      ->type_name("KEY");
  CLI::Option* every =
      app.add_option("--every", dataset.every, "take every Nth step of each demo or episode")
          ->capture_default_str()
          ->type_name("N");
  FeatureSpec& features = options.features;
  std::vector<CLI::Option*> linear;
  linear.push_back(
      app.add_option("--thumbnail", features.thumbnail, "side of the grey thumbnail (0: none)")
          ->capture_default_str()
          ->type_name("T"));
  linear.push_back(
      app.add_option("--cells", features.cells, "side of the orientation histogram grid (0: none)")
          ->capture_default_str()
          ->type_name("C"));
  linear.push_back(
      app.add_option("--orientations", features.orientations, "orientation bins, a multiple of 8")
          ->capture_default_str()
          ->type_name("B"));
  FitOptions& fitting = options.fitting;
  linear.push_back(app.add_option("--regularization", fitting.regularization, "L2 weight lambda")
                       ->capture_default_str()
                       ->type_name("LAMBDA"));
  app.add_option("--held-out", fitting.held_out, "fraction of the images held out")
      ->capture_default_str()
      ->type_name("FRACTION");
  app.add_option("--seed", fitting.seed,
                 "seed of the held-out split (and of a network's weights and batches)")
      ->capture_default_str()
      ->type_name("SEED");
  linear.push_back(
      app.add_option("--iterations", fitting.max_iterations, "at most this many Newton steps")
          ->capture_default_str()
          ->type_name("N"));
  add_max_pixels_option(app, options.max_pixels);

  NetworkFitOptions& net = options.net;
  std::vector<CLI::Option*> network;
  app.add_option("--network", options.network,
                 "train a network instead: gcnn (group-equivariant CNN) or refcnn (CNN and a "
                 "reference vector), written as TorchScript")
      ->type_name("KIND");
  network.push_back(app.add_option("--preprocessing", options.preprocessing_path,
                                   "write the network's pre-processing file here (default: "
                                   "MODEL with .json)")
                        ->type_name("FILE"));
  network.push_back(app.add_option("--input-size", net.input_size,
                                   "side of the network's square input (default: the first "
                                   "canvas's, at most 64)")
                        ->type_name("S"));
  network.push_back(
      app.add_option("--channels", net.channels,
                     "the network's input: grey, rgb or bgr (default: grey for grey images)")
          ->type_name("CH"));
  network.push_back(app.add_option("--layers", net.layers, "convolution layers")
                        ->capture_default_str()
                        ->type_name("L"));
  network.push_back(app.add_option("--kernel", net.kernel, "filter side (odd)")
                        ->capture_default_str()
                        ->type_name("K"));
  network.push_back(app.add_option("--width", net.width,
                                   "regular fields (gcnn) or channels (refcnn) per layer "
                                   "(default: about 32 channels; refcnn 16)")
                        ->type_name("W"));
  network.push_back(
      app.add_option("--features", net.features, "refcnn: length of the feature vector")
          ->capture_default_str()
          ->type_name("D"));
  std::string pool = "mean";
  network.push_back(app.add_option("--pool", pool, "the global pool over pixels: mean or max")
                        ->capture_default_str()
                        ->check(CLI::IsMember({"mean", "max"}))
                        ->type_name("POOL"));
  network.push_back(app.add_option("--epochs", net.epochs, "passes over the training images")
                        ->capture_default_str()
                        ->type_name("E"));
  network.push_back(app.add_option("--batch", net.batch, "images per step")
                        ->capture_default_str()
                        ->type_name("B"));
  network.push_back(app.add_option("--learning-rate", net.learning_rate,
                                   "Adam's initial learning rate (cosine decay to 0)")
                        ->capture_default_str()
                        ->type_name("R"));
  network.push_back(
      app.add_option("--weight-decay", net.weight_decay, "decoupled weight decay (AdamW)")
          ->capture_default_str()
          ->type_name("W"));
  network.push_back(
      app.add_option("--intra-threads", net.threads, "threads of the training (libtorch)")
          ->capture_default_str()
          ->type_name("N"));
  network.push_back(app.add_flag("--checkpoint", net.checkpoints,
                                 "write the model after every epoch (an interrupted run keeps "
                                 "the last)"));
  app.footer(
      "With no INPUT, or when INPUT is -, read a frame stream on standard input.\n"
      "With --dataset hdf5 or rlds, INPUT... are the dataset's files.\n"
      "See eq-fit(1) and eq(7).");
  return run_tool(app, argc, argv, [&] {
    if (!dataset.format.empty()) {
      dataset.files = input_paths;
    } else if (input_paths.size() > 1) {
      throw UsageError("give one folder or frame stream as INPUT, not " +
                       std::to_string(input_paths.size()) +
                       " (several files are read with --dataset hdf5 or rlds)");
    } else if (!input_paths.empty()) {
      options.inputs.images = input_paths[0];
    }
    options.every_given = every->count() > 0;
    for (const CLI::Option* o : linear) {
      if (o->count() > 0)
        options.linear_options_given.push_back(o->get_name());
    }
    for (const CLI::Option* o : network) {
      if (o->count() > 0)
        options.network_options_given.push_back(o->get_name());
    }
    options.net.pool_max = pool == "max";
    options.net.held_out = options.fitting.held_out;
    options.net.seed = options.fitting.seed;
    return run_fit(options);
  });
}

}  // namespace eq::app
