// Shards of a dataset's file list (lib/eq/dataset/shard.hpp): the order, the round-robin parts
// (every file in exactly one part, whatever N), and the Slurm environment of job arrays, with
// the environments Slurm 22.05 set on this machine for --array=0-5, 1-8:3 and 3,5
// (tests/cli/dataset_slurm.sh runs the real thing).
#include <gtest/gtest.h>

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "eq/dataset/shard.hpp"
#include "eq/error.hpp"

namespace eq::dataset {
namespace {

Environment fake_environment(std::map<std::string, std::string> variables) {
  return [variables](const std::string& name) -> std::optional<std::string> {
    const auto found = variables.find(name);
    if (found == variables.end())
      return std::nullopt;
    return found->second;
  };
}

// A Slurm array task's variables: ID, COUNT, MIN, MAX, STEP.
Environment slurm_task(int id, int count, int min, int max, int step = 1) {
  return fake_environment({{"SLURM_ARRAY_TASK_ID", std::to_string(id)},
                           {"SLURM_ARRAY_TASK_COUNT", std::to_string(count)},
                           {"SLURM_ARRAY_TASK_MIN", std::to_string(min)},
                           {"SLURM_ARRAY_TASK_MAX", std::to_string(max)},
                           {"SLURM_ARRAY_TASK_STEP", std::to_string(step)}});
}

// The message of the eq::Error that resolve_shard throws, or "" when it throws none.
std::string shard_error(const std::string& index, const std::string& count,
                        const Environment& environment = fake_environment({})) {
  try {
    resolve_shard(index, count, environment);
  } catch (const UsageError& e) {
    return std::string("usage error (two lines): ") + e.what();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(DatasetShard, NoneWithoutOptions) {
  EXPECT_FALSE(resolve_shard("", "", fake_environment({})).has_value());
}

TEST(DatasetShard, NumbersGiven) {
  const auto shard = resolve_shard("3", "8", fake_environment({}));
  ASSERT_TRUE(shard);
  EXPECT_EQ(shard->index, 3u);
  EXPECT_EQ(shard->count, 8u);
  EXPECT_EQ(describe(*shard), "shard 3 of 8");
  EXPECT_EQ(resolve_shard("0", "1", fake_environment({}))->count, 1u);
}

TEST(DatasetShard, BadNumbersAreOneLineErrors) {
  EXPECT_EQ(shard_error("8", "8"),
            "--shard-index 8 is out of range: with --num-shards 8 the shards are 0 to 7");
  EXPECT_EQ(shard_error("0", "0"), "--num-shards 0: a dataset is split into 1 or more shards");
  EXPECT_EQ(shard_error("slurm", "0"), "--num-shards 0: a dataset is split into 1 or more shards");
  EXPECT_EQ(shard_error("-1", "4"), "--shard-index '-1' is not a shard number (or 'slurm')");
  EXPECT_EQ(shard_error("2", "x"), "--num-shards 'x' is not a number of shards");
  EXPECT_EQ(shard_error("2", "-3"), "--num-shards '-3' is not a number of shards");
  EXPECT_EQ(shard_error("1.5", "4"), "--shard-index '1.5' is not a shard number (or 'slurm')");
  EXPECT_EQ(shard_error("2", ""), "--shard-index 2 needs --num-shards N");
  EXPECT_EQ(shard_error("", "4"), "--num-shards 4 needs --shard-index I (or --shard-index slurm)");
  EXPECT_EQ(shard_error("SLURM", "4"), "--shard-index 'SLURM' is not a shard number (or 'slurm')");
  EXPECT_EQ(shard_error("0", "99999999999999"),
            "--num-shards '99999999999999' is not a number of shards");
}

TEST(DatasetShard, SlurmArrayIsTheSet) {
  // sbatch --array=0-5: COUNT 6, MIN 0, MAX 5, STEP 1.
  for (int id = 0; id <= 5; ++id) {
    const auto shard = resolve_shard("slurm", "", slurm_task(id, 6, 0, 5));
    ASSERT_TRUE(shard);
    EXPECT_EQ(shard->index, static_cast<std::size_t>(id));
    EXPECT_EQ(shard->count, 6u);
  }
  // An offset array, --array=1-8: task 1 is shard 0, task 8 shard 7.
  EXPECT_EQ(resolve_shard("slurm", "", slurm_task(1, 8, 1, 8))->index, 0u);
  EXPECT_EQ(resolve_shard("slurm", "", slurm_task(8, 8, 1, 8))->index, 7u);
  // A stepped array, --array=1-8:3 (tasks 1, 4, 7): shards 0, 1, 2 of 3.
  EXPECT_EQ(resolve_shard("slurm", "", slurm_task(4, 3, 1, 7, 3))->index, 1u);
  EXPECT_EQ(resolve_shard("slurm", "", slurm_task(7, 3, 1, 7, 3))->count, 3u);
  // Without SLURM_ARRAY_TASK_STEP (older Slurm): a step of 1.
  const auto no_step = resolve_shard("slurm", "",
                                     fake_environment({{"SLURM_ARRAY_TASK_ID", "2"},
                                                       {"SLURM_ARRAY_TASK_COUNT", "4"},
                                                       {"SLURM_ARRAY_TASK_MIN", "0"},
                                                       {"SLURM_ARRAY_TASK_MAX", "3"}}));
  EXPECT_EQ(no_step->index, 2u);
}

TEST(DatasetShard, SlurmListArrayIsRefusedWithoutACount) {
  // sbatch --array=3,5: COUNT 2, MIN 3, MAX 5, STEP 1 (as Slurm 22.05 sets them).
  const std::string message = shard_error("slurm", "", slurm_task(5, 2, 3, 5));
  EXPECT_EQ(message,
            "--shard-index slurm: the job array (task 5 of 2, IDs 3 to 5 by 1) is not one range of "
            "task IDs; give --num-shards N and use the shard indices as task IDs");
}

TEST(DatasetShard, SlurmTaskIdsAreShardsWithACount) {
  // The resubmission of two failed shards of 8: sbatch --array=3,5 ... --num-shards 8.
  EXPECT_EQ(resolve_shard("slurm", "8", slurm_task(5, 2, 3, 5))->index, 5u);
  EXPECT_EQ(resolve_shard("slurm", "8", slurm_task(3, 2, 3, 5))->count, 8u);
  EXPECT_EQ(shard_error("slurm", "8", slurm_task(8, 8, 1, 8)),
            "--shard-index slurm: SLURM_ARRAY_TASK_ID 8 is out of range: with --num-shards 8 the "
            "task IDs are the shards, 0 to 7");
  // Only the task ID is needed then.
  EXPECT_EQ(resolve_shard("slurm", "4", fake_environment({{"SLURM_ARRAY_TASK_ID", "1"}}))->index,
            1u);
}

TEST(DatasetShard, SlurmVariablesMissingOrBad) {
  EXPECT_EQ(shard_error("slurm", ""),
            "--shard-index slurm: SLURM_ARRAY_TASK_ID is not set (this is not a task of a Slurm "
            "job array: sbatch --array=...)");
  EXPECT_EQ(shard_error("slurm", "4"),
            "--shard-index slurm: SLURM_ARRAY_TASK_ID is not set (this is not a task of a Slurm "
            "job array: sbatch --array=...)");
  EXPECT_EQ(shard_error("slurm", "", fake_environment({{"SLURM_ARRAY_TASK_ID", "2"}})),
            "--shard-index slurm: SLURM_ARRAY_TASK_COUNT is not set (this is not a task of a "
            "Slurm job array: sbatch --array=...)");
  EXPECT_EQ(shard_error(
                "slurm", "",
                fake_environment({{"SLURM_ARRAY_TASK_ID", "2"}, {"SLURM_ARRAY_TASK_COUNT", "4"}})),
            "--shard-index slurm: SLURM_ARRAY_TASK_MIN is not set (this is not a task of a Slurm "
            "job array: sbatch --array=...)");
  EXPECT_EQ(shard_error("slurm", "", fake_environment({{"SLURM_ARRAY_TASK_ID", ""}})),
            "--shard-index slurm: SLURM_ARRAY_TASK_ID is '', not a task number");
  EXPECT_EQ(shard_error("slurm", "4", fake_environment({{"SLURM_ARRAY_TASK_ID", "x1"}})),
            "--shard-index slurm: SLURM_ARRAY_TASK_ID is 'x1', not a task number");
}

TEST(DatasetShard, OrderIsByFileNameWhateverThePaths) {
  const std::vector<std::string> inputs = {"/b/x-00002", "a/x-00000", "x-00003", "/z/y/x-00001"};
  EXPECT_EQ(shard_files(inputs, std::nullopt),
            (std::vector<std::string>{"a/x-00000", "/z/y/x-00001", "/b/x-00002", "x-00003"}));
  // Byte order, not the locale's: upper case before lower case, '-' before digits.
  EXPECT_EQ(shard_files({"b", "B", "a-1", "a1", "a"}, std::nullopt),
            (std::vector<std::string>{"B", "a", "a-1", "a1", "b"}));
}

TEST(DatasetShard, PartsAreRoundRobin) {
  const std::vector<std::string> inputs = {"f4", "f0", "f2", "f1", "f3", "f5", "f6"};
  EXPECT_EQ(shard_files(inputs, Shard{0, 3}), (std::vector<std::string>{"f0", "f3", "f6"}));
  EXPECT_EQ(shard_files(inputs, Shard{1, 3}), (std::vector<std::string>{"f1", "f4"}));
  EXPECT_EQ(shard_files(inputs, Shard{2, 3}), (std::vector<std::string>{"f2", "f5"}));
  EXPECT_TRUE(shard_files(inputs, Shard{7, 9}).empty());
}

// Whatever N, the parts cover the list exactly once, and differ in size by at most one.
TEST(DatasetShard, PartsCoverTheListOnce) {
  std::vector<std::string> inputs;
  for (int i = 0; i < 23; ++i)
    inputs.push_back("dir/shard-" + std::to_string(1000 + (i * 7) % 23));
  for (std::size_t n = 1; n <= 30; ++n) {
    std::multiset<std::string> seen;
    std::size_t smallest = inputs.size(), largest = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const auto part = shard_files(inputs, Shard{i, n});
      seen.insert(part.begin(), part.end());
      smallest = std::min(smallest, part.size());
      largest = std::max(largest, part.size());
    }
    EXPECT_EQ(seen, std::multiset<std::string>(inputs.begin(), inputs.end())) << "N = " << n;
    EXPECT_LE(largest - smallest, 1u) << "N = " << n;
  }
}

}  // namespace
}  // namespace eq::dataset
