#pragma once
// eq-dataset hdf5: LIBERO and robomimic HDF5 files (eq-dataset(1), HDF5).
//
// A file holds demonstrations data/demo_<i> with T steps each: image datasets such as
// obs/agentview_rgb (T x H x W x C uint8), actions (T x 7) and other per-step datasets, with
// attributes on data and on each demo. The output file is the input copied object by object
// (H5Ocopy: every group, dataset and attribute as it was, chunking, compression and fill
// values included), then, for every demo holding the first --image dataset, each step's images
// rewritten in place by their canonical images (the first decides the transform; the canvas
// must be the image's own size, which square images satisfy) and the float datasets the
// action schema changed rewritten with the canonical values, in their own type.
//
// The step document of a demo holds every float dataset of the demo with T rows (rank 1 or
// 2), by its path below the demo split at "/": {"actions": [7 numbers], "obs": {"ee_pos": [3
// numbers], ...}, "states": [...]}; a rank-1 dataset gives one-element arrays.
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
