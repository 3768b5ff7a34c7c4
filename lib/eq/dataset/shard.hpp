#pragma once
// Which part of a dataset's file list one task of a job takes (eq-dataset(1), "Shards"):
// --shard-index I --num-shards N, or --shard-index slurm in a task of a Slurm job array.
//
// The order: the input files sorted by file name (the last component of the path), byte by
// byte, so that every host and every task sees one order whatever its glob, locale or path
// prefix gave; file names are unique within a run (file_run.hpp). Part I of N holds the files
// at positions I, I + N, I + 2N, ... of that order (round robin, as datatrove's get_shard
// deals them), so the parts differ by at most one file and a run of large neighbouring files
// is spread over the tasks. A part may hold no file (N above the number of files).
//
// A task's outputs depend on its files alone, so any N and any assignment of the parts to
// tasks writes the bytes of a single run.
//
// --shard-index slurm reads the task from the environment Slurm sets for a job array:
//   - with --num-shards N, the task IDs are the shard indices: I = SLURM_ARRAY_TASK_ID
//     (`sbatch --array=0-7` runs the 8 parts, `--array=3,5` redoes two of them);
//   - without it, the array is the whole set: N = SLURM_ARRAY_TASK_COUNT and I =
//     (SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN) / SLURM_ARRAY_TASK_STEP, for an array that
//     is one range (`--array=0-7`, `1-8` and `0-14:2` all give parts 0 to 7); a list of task
//     IDs (`3,5`) is refused, since its count is not the set's.

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace eq::dataset {

struct Shard {
  std::size_t index = 0;  // 0 <= index < count
  std::size_t count = 1;
};

// Looks a variable up: its value, or nothing when it is not set.
using Environment = std::function<std::optional<std::string>(const std::string& name)>;

// The process's own environment (getenv).
Environment process_environment();

// The shard that `index` ("" for none, a number, or "slurm") and `count` ("" for none, or a
// number) name. Nothing when neither is given. Throws eq::Error (one line: the option, the bad
// value and what is wrong) for an index without a count or the reverse, a count below 1, a
// number that is not one, an index outside 0..N-1, and, for "slurm", a variable that is not
// set or not a number, or an array that is not one range (without a count).
std::optional<Shard> resolve_shard(const std::string& index, const std::string& count,
                                   const Environment& environment);

// The files of `shard` in the order above; without a shard, all of them in that order.
std::vector<std::string> shard_files(const std::vector<std::string>& inputs,
                                     const std::optional<Shard>& shard);

// "shard 3 of 8": the shard for messages.
std::string describe(const Shard& shard);

}  // namespace eq::dataset
