#include "eq/dataset/dataset_options.hpp"

#include "eq/batch/ordered_pool.hpp"
#include "eq/error.hpp"

namespace eq::dataset {

void DatasetOptions::validate() const {
  batch::worker_count(jobs);
  if (png_level < 0 || png_level > 9) {
    throw Error("--png-level " + std::to_string(png_level) +
                ": a PNG level is 0 (stored) to 9 (smallest), 1 the default");
  }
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
  if (check && (resume || overwrite || fsync))
    throw UsageError(
        "--check writes nothing under -O DIR: not with --resume, --overwrite or --fsync");
  if (resume && overwrite)
    throw UsageError("--resume keeps finished outputs and --overwrite replaces them: pick one");
}

}  // namespace eq::dataset
