#pragma once
// The metadata files beside a dataset's files, and what eq-dataset changed (eq-dataset(1)).
//
// copy_metadata() copies each of `names` (e.g. RLDS's dataset_info.json and features.json)
// from the folder of the first input in name order (shard.hpp; the same for every shard of a
// run) into the output folder, byte for byte: the canonical
// shards have the same features, shapes and counts. A copy already there with the same bytes
// (another host's, a resumed run's) is left; one with other bytes is an error unless
// `overwrite`. Names that are not beside the input are skipped.
//
// It also writes DIR/eq-dataset.json, the one place that says what changed: the format, the
// image keys (the first decides), the orbit and scorer, the schema's fields (as
// Schema::to_json writes them), and where the transform records are. Its bytes depend only on
// the options, so every host of a run writes the same file.

#include <string>
#include <vector>

#include "eq/action/json.hpp"
#include "eq/dataset/dataset_options.hpp"

namespace eq::dataset {

// `description` is the eq-dataset.json document; throws eq::Error naming a file that cannot
// be copied or written.
void copy_metadata(const DatasetOptions& options, const std::vector<std::string>& names,
                   const action::Json& description);

// The common part of eq-dataset.json for `format` ("rlds", "hdf5").
action::Json describe_run(const DatasetOptions& options, const std::string& format,
                          const action::Json& schema);

}  // namespace eq::dataset
