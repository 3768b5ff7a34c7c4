#pragma once
// The options every format of eq-dataset shares (eq-dataset(1); declared by app/dataset.cpp):
//
//   -O, --out-dir DIR     write the canonical files under DIR (which must exist), same names
//   -i, --image KEY       an image feature or dataset, repeatable; the first decides each
//                         step's transform, the others are turned by it; images not named are
//                         copied as they are
//   -s, --schema SCHEMA   action fields of a step brought into the canonical frame (pointers
//   -f, --field SPEC      into the step document the format describes; as eq-uncanon(1))
//       --resume          skip files whose outputs (file and records) a previous run finished
//       --overwrite       replace existing outputs
//       --fsync           flush each output to disk before renaming it into place
//       --keep-going      report a bad file, leave it out, carry on, exit 2 at the end
//       --check           write nothing: canonicalize each file again and compare the result
//                         with the files a run left under -O DIR (file_run.hpp)
//   -j, --jobs N          worker threads for the steps of a file (0 = one per core)
//       --png-level L     rlds: the PNG level of the canonical images (io/png.hpp), 0 to 9
//       --shard-index I   work on part I of N of the file list only (shard.hpp), or the part
//       --num-shards N    of this task of a Slurm job array (--shard-index slurm)
// and the orbit and scorer options of eq(7).

#include <string>
#include <vector>

#include "eq/tool_options.hpp"

namespace eq::dataset {

struct DatasetOptions {
  OrbitOptions orbit;
  ScorerOptions scoring;
  std::string out_dir;
  std::vector<std::string> images;
  std::string schema;
  std::vector<std::string> fields;
  bool resume = false;
  bool overwrite = false;
  bool fsync = false;
  bool keep_going = false;
  bool check = false;  // --check: canonicalize again and compare with DIR's files (file_run.hpp)
  int jobs = 1;
  int png_level = 1;  // rlds only: 1 (libdeflate's fastest), 0 (stored, fastest, largest), 2-9
  std::string shard_index;  // "" (the whole list), a number, or "slurm" (shard.hpp)
  std::string num_shards;   // "" or a number; read by resolve_shard(), which says what is wrong
  std::vector<std::string> inputs;

  // Throws eq::UsageError for a missing -O or --image, or a bad -j, and eq::Error (one line)
  // for a PNG level outside 0..9; call after parsing.
  void validate() const;
};

}  // namespace eq::dataset
