#pragma once
// eq-dataset (eq-dataset(1)): canonicalize demonstration datasets in their own formats, file by
// file. One subcommand per format: `rlds` for RLDS episodes in TFRecord shards, `hdf5` for
// LIBERO and robomimic HDF5 files (dataset/rlds.hpp, dataset/hdf5.hpp). A format whose library
// was missing at configure time is not built in (this source is compiled into eq-dataset alone,
// with EQ_DATASET_RLDS and EQ_DATASET_HDF5 saying which are); --list-formats says which are.

namespace eq::app {

// The eq-dataset command: parses argv and runs (app/run_tool.hpp).
int dataset_main(int argc, char** argv);

}  // namespace eq::app
