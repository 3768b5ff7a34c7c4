#include "eq/dataset/shard.hpp"

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <filesystem>

#include "eq/error.hpp"

namespace eq::dataset {
namespace {

// A count or index, or more shards than anyone has files: decimal digits only, no sign.
constexpr unsigned long long kShardMaximum = 1'000'000'000ULL;

std::optional<unsigned long long> shard_number(const std::string& text) {
  if (text.empty() || text.size() > 12 ||
      !std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return std::nullopt;
  unsigned long long value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || value > kShardMaximum)
    return std::nullopt;
  return value;
}

// A Slurm variable's value as a number; throws naming it when it is not set or not a number.
unsigned long long shard_slurm_number(const Environment& environment, const std::string& name) {
  const std::optional<std::string> value = environment(name);
  if (!value) {
    throw Error("--shard-index slurm: " + name +
                " is not set (this is not a task of a Slurm job array: sbatch --array=...)");
  }
  const auto number = shard_number(*value);
  if (!number)
    throw Error("--shard-index slurm: " + name + " is " + quote(*value) + ", not a task number");
  return *number;
}

std::string shard_file_name(const std::string& path) {
  return std::filesystem::path(path).filename().string();
}

}  // namespace

Environment process_environment() {
  return [](const std::string& name) -> std::optional<std::string> {
    const char* value = std::getenv(name.c_str());
    if (!value)
      return std::nullopt;
    return std::string(value);
  };
}

std::optional<Shard> resolve_shard(const std::string& index, const std::string& count,
                                   const Environment& environment) {
  if (index.empty() && count.empty())
    return std::nullopt;
  std::optional<unsigned long long> n;
  if (!count.empty()) {
    n = shard_number(count);
    if (!n)
      throw Error("--num-shards " + quote(count) + " is not a number of shards");
    if (*n == 0)
      throw Error("--num-shards 0: a dataset is split into 1 or more shards");
  }
  if (index.empty())
    throw Error("--num-shards " + count + " needs --shard-index I (or --shard-index slurm)");
  if (index != "slurm") {
    const auto i = shard_number(index);
    if (!i)
      throw Error("--shard-index " + quote(index) + " is not a shard number (or 'slurm')");
    if (!n)
      throw Error("--shard-index " + index + " needs --num-shards N");
    if (*i >= *n) {
      throw Error("--shard-index " + index + " is out of range: with --num-shards " + count +
                  " the shards are 0 to " + std::to_string(*n - 1));
    }
    return Shard{static_cast<std::size_t>(*i), static_cast<std::size_t>(*n)};
  }
  const unsigned long long id = shard_slurm_number(environment, "SLURM_ARRAY_TASK_ID");
  if (n) {
    if (id >= *n) {
      throw Error("--shard-index slurm: SLURM_ARRAY_TASK_ID " + std::to_string(id) +
                  " is out of range: with --num-shards " + count +
                  " the task IDs are the shards, 0 to " + std::to_string(*n - 1));
    }
    return Shard{static_cast<std::size_t>(id), static_cast<std::size_t>(*n)};
  }
  const unsigned long long tasks = shard_slurm_number(environment, "SLURM_ARRAY_TASK_COUNT");
  const unsigned long long first = shard_slurm_number(environment, "SLURM_ARRAY_TASK_MIN");
  const unsigned long long last = shard_slurm_number(environment, "SLURM_ARRAY_TASK_MAX");
  unsigned long long step = 1;
  if (environment("SLURM_ARRAY_TASK_STEP"))
    step = shard_slurm_number(environment, "SLURM_ARRAY_TASK_STEP");
  if (tasks == 0 || step == 0 || last < first || id < first || id > last ||
      (id - first) % step != 0 || first + (tasks - 1) * step != last) {
    throw Error("--shard-index slurm: the job array (task " + std::to_string(id) + " of " +
                std::to_string(tasks) + ", IDs " + std::to_string(first) + " to " +
                std::to_string(last) + " by " + std::to_string(step) +
                ") is not one range of task IDs; give --num-shards N and use the shard "
                "indices as task IDs");
  }
  return Shard{static_cast<std::size_t>((id - first) / step), static_cast<std::size_t>(tasks)};
}

std::vector<std::string> shard_files(const std::vector<std::string>& inputs,
                                     const std::optional<Shard>& shard) {
  std::vector<std::string> sorted = inputs;
  std::stable_sort(sorted.begin(), sorted.end(), [](const std::string& a, const std::string& b) {
    return shard_file_name(a) < shard_file_name(b);
  });
  if (!shard)
    return sorted;
  std::vector<std::string> part;
  for (std::size_t i = shard->index; i < sorted.size(); i += shard->count)
    part.push_back(sorted[i]);
  return part;
}

std::string describe(const Shard& shard) {
  return "shard " + std::to_string(shard.index) + " of " + std::to_string(shard.count);
}

}  // namespace eq::dataset
