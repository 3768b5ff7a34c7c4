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
// Two runs on one file at once (a task resubmitted while its first attempt still runs) each
// write their own temporary files; the first to finish renames its outputs into place. The
// second, at its end, finds them: with `resume` it keeps them and renames nothing (said on
// stderr), without `resume` or `overwrite` it refuses to replace them (a bad file), and with
// `overwrite` it replaces them with its own (the same bytes, for the same command).
//
// Progress: the steps done, on stderr when it is a terminal (batch/progress.hpp).

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "eq/batch/progress.hpp"
#include "eq/dataset/dataset_options.hpp"
#include "eq/dataset/step_canonicalizer.hpp"
#include "eq/io/atomic_file.hpp"

namespace eq::dataset {

// Works `input` into `output` (the data file) and `records` (its transform records, JSON
// Lines), both final paths the work writes through io::AtomicFile and renames into place with
// commit_outputs().
using FileWork = std::function<void(const std::string& input, const std::string& output,
                                    const std::string& records, batch::Progress& progress)>;

// The end of a FileWork: renames the data file (`commit_data`, which renames `output`'s
// temporary file) and then `records` into place. With options.resume, when `output`'s records
// appeared while this run worked (another run on the same file finished first), renames
// nothing, says so on stderr and returns false: the other run's outputs stay as they are.
bool commit_outputs(const DatasetOptions& options, const std::string& output,
                    const std::function<void()>& commit_data, io::AtomicFile& records);

// Returns kExitSuccess, or kExitTrouble when keep_going left files out. Throws eq::UsageError
// when two inputs have one file name (their outputs would collide).
int run_files(const DatasetOptions& options, const FileWork& work);

// The first difference between two data files of a format (`fresh`, just canonicalized, and
// `existing`, found under -O DIR), named by its place ("record 3 feature 'steps/action' value
// 12: ..."), or nothing when they hold the same.
using FileCompare = std::function<std::optional<std::string>(const std::string& fresh,
                                                             const std::string& existing)>;

// --check (eq-dataset(1), "Checking a canonical dataset"): for each input FILE, DIR/NAME and
// DIR/NAME.eq.jsonl must exist; FILE is canonicalized again, by `work`, into a temporary folder
// in DIR (removed afterwards), and the fresh records are compared line by line with
// NAME.eq.jsonl, then the fresh file with NAME by `compare`. One line per file on stdout:
// "'DIR/NAME': the same as canonicalizing 'FILE' again", or "'DIR/NAME': differs from
// canonicalizing 'FILE' again: DIFFERENCE". Returns kExitSuccess when every file is the same,
// kExitViolation when one differs, kExitTrouble when one could not be checked (said on stderr;
// without keep_going the first such file throws).
int check_files(const DatasetOptions& options, const FileWork& work, const FileCompare& compare);

// What a format adds to run_files(): its name and what it changes (for eq-dataset.json), the
// metadata files copied from beside the inputs (metadata.hpp), and how its files compare.
struct FormatRun {
  std::string format;
  std::string changed;
  std::vector<std::string> metadata;
  FileCompare compare;
  action::Json settings = action::Json::object();  // added to eq-dataset.json ("png_level")
};

// A whole run of one format: validates the options, takes the files of the shard the options
// name (shard.hpp: all of them without one), makes the step canonicalizer for the worker
// threads, runs the work make_work() gives over the files, then writes the metadata (after the
// files, so that a run that fails leaves nothing it did not finish; every shard writes the
// same). Returns the exit status as run_files() does. With options.check, check_files()
// instead, and no metadata.
int run_format(const DatasetOptions& options, const FormatRun& format,
               const std::function<FileWork(const StepCanonicalizer&, int threads)>& make_work);

// The name of the records beside an output: "NAME.eq.jsonl".
std::string records_path(const std::string& output);

}  // namespace eq::dataset
