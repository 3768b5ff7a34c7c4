// eq-dataset: canonicalize demonstration datasets in their own formats, file by file.
//
// One subcommand per format (eq-dataset(1)): `rlds` for RLDS episodes in TFRecord shards,
// `hdf5` for LIBERO and robomimic HDF5 files. Each
// input file becomes a file of the same name and layout under -O DIR, its images canonical and
// its action fields in the canonical frame, with its transform records beside it. A format
// whose library was missing at configure time is not built in; --list-formats says which are.
// The work is lib/eq/dataset/'s.
#include <cstdio>

#include "eq/cli.hpp"
#include "eq/dataset/dataset_options.hpp"
#include "eq/error.hpp"
#ifdef EQ_DATASET_RLDS
#include "eq/dataset/rlds.hpp"
#endif
#ifdef EQ_DATASET_HDF5
#include "eq/dataset/hdf5.hpp"
#endif

int main(int argc, char** argv) {
  CLI::App app{"Canonicalize demonstration datasets in their own formats, file by file.",
               "eq-dataset"};
  bool list_formats = false;
  app.add_flag("--list-formats", list_formats, "list the formats this build reads, and exit");
  app.require_subcommand(0, 1);

  eq::dataset::DatasetOptions rlds;
  CLI::App* rlds_command =
      app.add_subcommand("rlds", "RLDS episodes in TFRecord shards (tf.train.Example)");
  rlds.add_to(*rlds_command, "TFRecord shards (NAME-train.tfrecord-00000-of-00016 ...)");
  eq::dataset::DatasetOptions hdf5;
  CLI::App* hdf5_command =
      app.add_subcommand("hdf5", "LIBERO and robomimic HDF5 files (data/demo_<i>/...)");
  hdf5.add_to(*hdf5_command, "HDF5 files, one per task");

  return eq::run_tool(app, argc, argv, [&] {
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
        return (eq::ScorerOptions::print_list(), 0);
      return eq::dataset::run_rlds(rlds);
#else
      throw eq::Error("this eq-dataset was built without the rlds format (protobuf was missing)");
#endif
    }
    if (hdf5_command->parsed()) {
#ifdef EQ_DATASET_HDF5
      if (hdf5.scoring.list)
        return (eq::ScorerOptions::print_list(), 0);
      return eq::dataset::run_hdf5(hdf5);
#else
      throw eq::Error("this eq-dataset was built without the hdf5 format (libhdf5 was missing)");
#endif
    }
    throw eq::UsageError("a format is required: eq-dataset rlds|hdf5 ... (see --help)");
  });
}
