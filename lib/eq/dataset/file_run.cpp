#include "eq/dataset/file_run.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <set>

#include "eq/batch/ordered_pool.hpp"
#include "eq/dataset/metadata.hpp"
#include "eq/dataset/shard.hpp"
#include "eq/diagnostics.hpp"
#include "eq/error.hpp"
#include "eq/exit_status.hpp"
#include "eq/io/line_reader.hpp"
#include "eq/json_limits.hpp"

namespace eq::dataset {

std::string records_path(const std::string& output) {
  return output + ".eq.jsonl";
}

namespace {

// Runs the work on one file. A bad file (eq::Error) ends the run, or with keep_going is said on
// stderr and makes `status` kExitTrouble; a usage error always ends it.
void one_file(const DatasetOptions& options, int& status, const std::function<void()>& work) {
  try {
    work();
  } catch (const UsageError&) {
    throw;
  } catch (const Error& e) {
    if (!options.keep_going)
      throw;
    warn(e.what());
    status = kExitTrouble;
  }
}

// Throws eq::UsageError when an input names no file or two inputs have one file name (their
// outputs would collide).
void check_file_names(const std::vector<std::string>& inputs) {
  std::set<std::string> names;
  for (const auto& input : inputs) {
    const std::string name = std::filesystem::path(input).filename().string();
    if (name.empty() || name == "." || name == "..")
      throw UsageError("the input " + quote(input) + " names no file");
    if (!names.insert(name).second)
      throw UsageError("two inputs are called " + quote(name) + ": their outputs would collide");
  }
}

}  // namespace

int run_files(const DatasetOptions& options, const FileWork& work) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(options.out_dir, ec))
    throw Error("the output folder " + quote(options.out_dir) + " is not an existing folder");
  check_file_names(options.inputs);
  batch::Progress progress(true, std::nullopt);
  int status = kExitSuccess;
  for (const auto& input : options.inputs) {
    const std::string output = (fs::path(options.out_dir) / fs::path(input).filename()).string();
    const std::string records = records_path(output);
    if (fs::exists(output, ec) && fs::equivalent(input, output, ec))
      throw UsageError("the output of " + quote(input) + " would replace it: pick another -O");
    if (options.resume && fs::is_regular_file(output, ec) && fs::is_regular_file(records, ec))
      continue;
    if (!options.overwrite && !options.resume) {
      for (const auto& path : {output, records}) {
        if (fs::exists(fs::symlink_status(path, ec)))
          throw Error(quote(path) +
                      " exists already; not overwriting it (--overwrite replaces it)");
      }
    }
    one_file(options, status, [&] { work(input, output, records, progress); });
  }
  progress.finish();
  return status;
}

bool commit_outputs(const DatasetOptions& options, const std::string& output,
                    const std::function<void()>& commit_data, io::AtomicFile& records) {
  std::error_code ec;
  if (options.resume && std::filesystem::is_regular_file(records.path(), ec) &&
      std::filesystem::is_regular_file(output, ec)) {
    warn(quote(output) + " was finished by another run while this one worked on it; kept it");
    return false;
  }
  try {
    commit_data();
    records.commit();
  } catch (const Error&) {
    // Without --resume or --overwrite, the commit refuses to replace what another run on the
    // same file renamed into place meanwhile (io::AtomicFile); say why.
    if (options.overwrite || !std::filesystem::exists(std::filesystem::symlink_status(output, ec)))
      throw;
    throw Error(quote(output) +
                " was written by another run while this one worked on it; not overwriting it "
                "(--resume keeps it)");
  }
  return true;
}

namespace {

// A fresh folder DIR/.eq-check-XXXXXX, removed with what is in it when this goes.
class TemporaryFolder {
 public:
  explicit TemporaryFolder(const std::string& parent) {
    std::string pattern = (std::filesystem::path(parent) / ".eq-check-XXXXXX").string();
    if (!mkdtemp(pattern.data()))
      throw Error("cannot make a temporary folder in " + quote(parent) + ": " +
                  std::strerror(errno));
    m_path = pattern;
  }
  ~TemporaryFolder() {
    std::error_code ec;
    std::filesystem::remove_all(m_path, ec);
  }
  TemporaryFolder(const TemporaryFolder&) = delete;
  TemporaryFolder& operator=(const TemporaryFolder&) = delete;
  const std::string& path() const { return m_path; }

 private:
  std::string m_path;
};

// The first line where two record files differ, or nothing.
std::optional<std::string> compare_records(const std::string& fresh, const std::string& existing) {
  io::LineReader a(fresh, false);
  io::LineReader b(existing, false);
  std::string la, lb;
  for (;;) {
    const bool more_a = a.next(la, kMaxJsonBytes);
    const bool more_b = b.next(lb, kMaxJsonBytes);
    const std::string where = quote(std::filesystem::path(existing).filename().string()) +
                              " line " + std::to_string(b.line_number() + (more_b ? 0 : 1));
    if (!more_a && !more_b)
      return std::nullopt;
    if (!more_b)
      return where + " is missing: " + la;
    if (!more_a)
      return where + " is one line too many: " + lb;
    if (la != lb)
      return where + ": recorded " + lb + ", canonicalizing again gives " + la;
  }
}

}  // namespace

int check_files(const DatasetOptions& options, const FileWork& work, const FileCompare& compare) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(options.out_dir, ec))
    throw Error("the output folder " + quote(options.out_dir) + " is not an existing folder");
  batch::Progress progress(true, std::nullopt);
  int status = kExitSuccess;
  for (const auto& input : options.inputs) {
    const std::string output = (fs::path(options.out_dir) / fs::path(input).filename()).string();
    const std::string records = records_path(output);
    one_file(options, status, [&] {
      for (const auto& path : {output, records}) {
        if (!fs::is_regular_file(path, ec))
          throw Error(quote(path) + " is missing: " + quote(input) +
                      " was not canonicalized into " + quote(options.out_dir));
      }
      const TemporaryFolder folder(options.out_dir);
      const std::string fresh = (fs::path(folder.path()) / fs::path(input).filename()).string();
      work(input, fresh, records_path(fresh), progress);
      std::optional<std::string> difference = compare_records(records_path(fresh), records);
      if (!difference)
        difference = compare(fresh, output);
      if (difference) {
        std::printf("%s: differs from canonicalizing %s again: %s\n", quote(output).c_str(),
                    quote(input).c_str(), difference->c_str());
        status = std::max(status, static_cast<int>(kExitViolation));
      } else {
        std::printf("%s: the same as canonicalizing %s again\n", quote(output).c_str(),
                    quote(input).c_str());
      }
      std::fflush(stdout);
    });
  }
  progress.finish();
  return status;
}

int run_format(const DatasetOptions& options, const FormatRun& format,
               const std::function<FileWork(const StepCanonicalizer&, int threads)>& make_work) {
  options.validate();
  const std::optional<Shard> shard =
      resolve_shard(options.shard_index, options.num_shards, process_environment());
  check_file_names(options.inputs);  // over the whole list: every shard refuses alike
  DatasetOptions task = options;
  if (shard)
    task.inputs = shard_files(options.inputs, shard);
  if (shard && task.inputs.empty()) {
    warn(describe(*shard) + " holds none of the " + std::to_string(options.inputs.size()) +
         " files: nothing to do");
  }
  const int threads = batch::worker_count(options.jobs);
  const StepCanonicalizer canonicalizer(options, threads);
  action::Json description = describe_run(options, format.format, canonicalizer.schema().to_json());
  description["changed"] = format.changed;
  for (const auto& [key, value] : format.settings.items())
    description[key] = value;
  if (options.check)
    return check_files(task, make_work(canonicalizer, threads), format.compare);
  const int status = run_files(task, make_work(canonicalizer, threads));
  copy_metadata(options, format.metadata, description);
  return status;
}

}  // namespace eq::dataset
