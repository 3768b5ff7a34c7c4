#include "eq/dataset/dataset_options.hpp"

#include "eq/batch/ordered_pool.hpp"
#include "eq/error.hpp"

namespace eq::dataset {

void DatasetOptions::add_to(CLI::App& app, const std::string& inputs_help) {
  orbit.add_to(app);
  scoring.add_to(app);
  app.add_option("-O,--out-dir", out_dir, "write the canonical files under DIR (it must exist)")
      ->type_name("DIR");
  app.add_option("-i,--image", images,
                 "an image key, repeatable: the first decides each step's transform, the others "
                 "are turned by it; other images are copied unchanged")
      ->type_name("KEY")
      ->allow_extra_args(false);
  app.add_option("-s,--schema", schema,
                 "bring a step's action fields into the canonical frame (schema file or inline "
                 "JSON, pointers into the step document)")
      ->type_name("SCHEMA");
  app.add_option("-f,--field", fields, "an action field shorthand, e.g. -f /action=...")
      ->type_name("SPEC")
      ->allow_extra_args(false);
  app.add_flag("--resume", resume, "skip files a previous run finished");
  app.add_flag("--overwrite", overwrite, "replace existing output files");
  app.add_flag("--fsync", fsync, "flush each output file to disk before renaming it into place");
  app.add_flag("--keep-going", keep_going, "report a bad file, carry on, exit 2 at the end");
  app.add_option("-j,--jobs", jobs, "worker threads for the steps of a file (0 = one per core)")
      ->capture_default_str();
  app.add_option("FILE", inputs, inputs_help)->required();
}

void DatasetOptions::validate() const {
  batch::worker_count(jobs);
  if (out_dir.empty())
    throw UsageError("-O DIR is required: the folder for the canonical files");
  if (images.empty())
    throw UsageError("--image KEY is required: the image that decides each step's transform");
  for (std::size_t i = 0; i < images.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (images[i] == images[j])
        throw UsageError("--image " + quote(images[i]) + " is given twice");
    }
  }
  if (resume && overwrite)
    throw UsageError("--resume keeps finished outputs and --overwrite replaces them: pick one");
}

}  // namespace eq::dataset
