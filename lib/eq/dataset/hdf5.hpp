#pragma once
// eq-dataset hdf5: LIBERO and robomimic HDF5 files (eq-dataset(1), HDF5).
//
// A file holds demonstrations data/demo_<i> with T steps each: image datasets such as
// obs/agentview_rgb (T x H x W x C uint8), actions (T x 7) and other per-step datasets, with
// attributes on data and on each demo. The output file is the input copied object by object
// (H5Ocopy: every group, dataset and attribute as it was, chunking, compression and fill
// values included), except that the --image datasets of the demos are created with their
// type, shape, creation properties and attributes but not copied; then, for every demo, each
// step's images are read from the input and their canonical images written in their place
// (the first decides the transform; the canvas must be the image's own size, which square
// images satisfy), and the float datasets the action schema changed are rewritten with the
// canonical values, in their own type. Steps are read and written one hyperslab at a time,
// without HDF5's sieve buffer and with a chunk cache that holds a step's chunks.
//
// The step document of a demo holds every float dataset of the demo with T rows (rank 1 or
// 2), by its path below the demo split at "/": {"actions": [7 numbers], "obs": {"ee_pos": [3
// numbers], ...}, "states": [...]}; a rank-1 dataset gives one-element arrays. (Only the
// datasets on the schema's pointers are read into it: the others cannot change the mapping.)
//
// The transform records are stored in the file, as the dataset eq_transforms of each demo (T
// variable-length UTF-8 strings, one transform record each as eq-canon -t writes them), and
// beside it in DIR/NAME.eq.jsonl with "demo" and "step" added. Memory: one step's images per
// step in flight, plus the demo's float datasets.

#include "eq/dataset/dataset_options.hpp"

namespace eq::dataset {

// Runs the hdf5 format over options.inputs (file_run.hpp); returns the exit status.
int run_hdf5(const DatasetOptions& options);

}  // namespace eq::dataset
