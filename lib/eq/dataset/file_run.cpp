#include "eq/dataset/file_run.hpp"

#include <filesystem>
#include <set>

#include "eq/batch/ordered_pool.hpp"
#include "eq/dataset/metadata.hpp"
#include "eq/diagnostics.hpp"
#include "eq/error.hpp"
#include "eq/exit_status.hpp"

namespace eq::dataset {

std::string records_path(const std::string& output) {
  return output + ".eq.jsonl";
}

int run_files(const DatasetOptions& options, const FileWork& work) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(options.out_dir, ec))
    throw Error("the output folder " + quote(options.out_dir) + " is not an existing folder");
  std::set<std::string> names;
  for (const auto& input : options.inputs) {
    const std::string name = fs::path(input).filename().string();
    if (name.empty() || name == "." || name == "..")
      throw UsageError("the input " + quote(input) + " names no file");
    if (!names.insert(name).second)
      throw UsageError("two inputs are called " + quote(name) + ": their outputs would collide");
  }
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
    try {
      work(input, output, records, progress);
    } catch (const UsageError&) {
      throw;
    } catch (const Error& e) {
      if (!options.keep_going)
        throw;
      warn(e.what());
      status = kExitTrouble;
    }
  }
  progress.finish();
  return status;
}

int run_format(const DatasetOptions& options, const FormatRun& format,
               const std::function<FileWork(const StepCanonicalizer&, int threads)>& make_work) {
  options.validate();
  const int threads = batch::worker_count(options.jobs);
  const StepCanonicalizer canonicalizer(options, threads);
  action::Json description = describe_run(options, format.format, canonicalizer.schema().to_json());
  description["changed"] = format.changed;
  const int status = run_files(options, make_work(canonicalizer, threads));
  copy_metadata(options, format.metadata, description);
  return status;
}

}  // namespace eq::dataset
