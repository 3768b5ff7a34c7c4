#pragma once
// A dataset run over files or shards (eq-dataset(1), "Files, resumption and failure"): each
// input FILE is worked into DIR/NAME (NAME its file name) and its transform records into
// DIR/NAME.eq.jsonl, independently of every other file, so that the same command maps over a
// list of shards on one machine or many.
//
// Both outputs are written to temporary names and renamed into place, the records last, so a
// file whose records exist is finished. With `resume` a finished file is skipped (and
// counted); an unfinished one (output without records: an interrupted run) is redone. Without
// `overwrite` an existing output is an error. A bad file throws eq::Error naming it and the
// place inside it; with `keep_going` it is reported on stderr, its outputs are not written and
// the run carries on, and the result is kExitTrouble.
//
// Progress: the steps done, on stderr when it is a terminal (batch/progress.hpp).

#include <functional>
#include <string>
#include <vector>

#include "eq/batch/progress.hpp"
#include "eq/dataset/dataset_options.hpp"
#include "eq/dataset/step_canonicalizer.hpp"

namespace eq::dataset {

// Works `input` into `output` (the data file) and `records` (its transform records, JSON
// Lines), both final paths the work writes through io::AtomicFile, records committed last.
using FileWork = std::function<void(const std::string& input, const std::string& output,
                                    const std::string& records, batch::Progress& progress)>;

// Returns kExitSuccess, or kExitTrouble when keep_going left files out. Throws eq::UsageError
// when two inputs have one file name (their outputs would collide).
int run_files(const DatasetOptions& options, const FileWork& work);

// What a format adds to run_files(): its name and what it changes (for eq-dataset.json), and the
// metadata files copied from beside the inputs (metadata.hpp).
struct FormatRun {
  std::string format;
  std::string changed;
  std::vector<std::string> metadata;
};

// A whole run of one format: validates the options, makes the step canonicalizer for the
// worker threads, runs the work make_work() gives over the files, then writes the metadata (after
// the files, so that a run that fails leaves nothing it did not finish). Returns the exit
// status as run_files() does.
int run_format(const DatasetOptions& options, const FormatRun& format,
               const std::function<FileWork(const StepCanonicalizer&, int threads)>& make_work);

// The name of the records beside an output: "NAME.eq.jsonl".
std::string records_path(const std::string& output);

}  // namespace eq::dataset
