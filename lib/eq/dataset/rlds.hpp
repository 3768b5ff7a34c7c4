#pragma once
// eq-dataset rlds: RLDS episodes in TFRecord shards (eq-dataset(1), RLDS).
//
// Each record of a shard is one tf.train.Example holding one episode, its step features
// flattened as tfds writes them: "steps/observation/image" a bytes list of one encoded image
// (PNG or JPEG) per step, "steps/action" a float list of T x 7 values, and so on. The number
// of steps T is the length of the first --image feature's list; every --image feature must
// have T images and every float feature under "steps/" a multiple of T values.
//
// For every step the images of the --image features are decoded, canonicalized (the first
// decides the transform: step_canonicalizer.hpp) and written back as PNG (lossless, so the
// exact properties hold; tfds decodes PNG whatever encoding features.json names). The step
// document the schema's pointers name is built from the float features under "steps/", the
// prefix dropped and the rest of the key split at "/" into nested members, each an array of
// the step's values: {"action": [7 numbers], "observation": {"state": [8 numbers]}}. The
// mapped values are stored back as float32. Every other feature is copied unchanged; the
// Example is written with its features in key order (deterministic serialization), framed
// with correct CRCs (tfrecord.hpp), into DIR/NAME, and the transform records, one line per
// step with "episode" (the record index) and "step" added, into DIR/NAME.eq.jsonl.
//
// Errors name the shard, the record and, for a step, the step and the feature:
// "'x-train.tfrecord-00000-of-00001' record 1 step 3 'steps/observation/image': ...".

#include "eq/dataset/dataset_options.hpp"

namespace eq::dataset {

// Runs the rlds format over options.inputs (file_run.hpp); returns the exit status.
int run_rlds(const DatasetOptions& options);

}  // namespace eq::dataset
