#include "eq/app/dataset.hpp"

#include <cstdio>

#include "eq/app/run_tool.hpp"
#include "eq/app/shared_options.hpp"
#include "eq/dataset/dataset_options.hpp"
#include "eq/error.hpp"
#ifdef EQ_DATASET_RLDS
#include "eq/dataset/rlds.hpp"
#endif
#ifdef EQ_DATASET_HDF5
#include "eq/dataset/hdf5.hpp"
#endif

namespace eq::app {
namespace {

// The options of dataset_options.hpp and the positional FILE... (described by `inputs_help`).
void add_dataset_options(CLI::App& app, dataset::DatasetOptions& o,
                         const std::string& inputs_help) {
  add_orbit_options(app, o.orbit);
  add_scorer_options(app, o.scoring);
  app.add_option("-O,--out-dir", o.out_dir, "write the canonical files under DIR (it must exist)")
      ->type_name("DIR");
  app.add_option("-i,--image", o.images,
                 "an image key, repeatable: the first decides each step's transform, the others "
                 "are turned by it; other images are copied unchanged")
      ->type_name("KEY")
      ->allow_extra_args(false);
  add_action_field_options(app, o.schema, o.fields, "the step document");
  app.add_flag("--resume", o.resume, "skip files a previous run finished");
  add_overwrite_option(app, o.overwrite);
  app.add_flag("--fsync", o.fsync, "flush each output file to disk before renaming it into place");
  app.add_flag("--keep-going", o.keep_going, "report a bad file, carry on, exit 2 at the end");
  app.add_flag("--check", o.check,
               "write nothing: canonicalize each file again and compare it with the files under "
               "-O DIR (exit 1 when one differs)");
  app.add_option("-j,--jobs", o.jobs, "worker threads for the steps of a file (0 = one per core)")
      ->capture_default_str()
      ->type_name("N");
  app.add_option("--shard-index", o.shard_index,
                 "work on shard I of --num-shards N of the files (sorted by name, dealt round "
                 "robin), or 'slurm': this task's of a Slurm job array")
      ->type_name("I|slurm");
  app.add_option("--num-shards", o.num_shards,
                 "the number of shards (with --shard-index slurm: the task IDs are the shards; "
                 "default there: the array's task count)")
      ->type_name("N");
  app.add_option("FILE", o.inputs, inputs_help)->required()->type_name("");
}

}  // namespace

int dataset_main(int argc, char** argv) {
  CLI::App app{"Canonicalize demonstration datasets in their own formats, file by file.",
               "eq-dataset"};
  bool list_formats = false;
  app.add_flag("--list-formats", list_formats, "list the formats this build reads, and exit");
  app.require_subcommand(0, 1);

  dataset::DatasetOptions rlds;
  CLI::App* rlds_command =
      app.add_subcommand("rlds", "RLDS episodes in TFRecord shards (tf.train.Example)");
  add_dataset_options(*rlds_command, rlds,
                      "TFRecord shards (NAME-train.tfrecord-00000-of-00016 ...)");
  rlds_command
      ->add_option("--png-level", rlds.png_level,
                   "PNG level of the canonical images: 1 libdeflate's fastest (default), 0 "
                   "stored (fastest write, files of the raw size), 2-9 zlib's (smaller, slower)")
      ->capture_default_str()
      ->type_name("L");
  dataset::DatasetOptions hdf5;
  CLI::App* hdf5_command =
      app.add_subcommand("hdf5", "LIBERO and robomimic HDF5 files (data/demo_<i>/...)");
  add_dataset_options(*hdf5_command, hdf5, "HDF5 files, one per task");

  return run_tool(app, argc, argv, [&] {
    if (list_formats) {
#ifdef EQ_DATASET_HDF5
      std::puts("hdf5");
#endif
#ifdef EQ_DATASET_RLDS
      std::puts("rlds");
#endif
      return 0;
    }
    if (rlds_command->parsed()) {
#ifdef EQ_DATASET_RLDS
      if (rlds.scoring.list)
        return (ScorerOptions::print_list(), 0);
      return dataset::run_rlds(rlds);
#else
      throw Error("this eq-dataset was built without the rlds format (protobuf was missing)");
#endif
    }
    if (hdf5_command->parsed()) {
#ifdef EQ_DATASET_HDF5
      if (hdf5.scoring.list)
        return (ScorerOptions::print_list(), 0);
      return dataset::run_hdf5(hdf5);
#else
      throw Error("this eq-dataset was built without the hdf5 format (libhdf5 was missing)");
#endif
    }
    throw UsageError("a format is required: eq-dataset rlds|hdf5 ... (see --help)");
  });
}

}  // namespace eq::app
