#include "eq/app/score.hpp"

#include <cerrno>
#include <cstring>
#include <memory>
#include <vector>

#include "eq/app/run_tool.hpp"
#include "eq/app/shared_options.hpp"
#include "eq/batch/image_fields.hpp"
#include "eq/batch/ordered_pool.hpp"
#include "eq/batch/progress.hpp"
#include "eq/batch/record_stream.hpp"
#include "eq/canon.hpp"
#include "eq/error.hpp"
#include "eq/exit_status.hpp"
#include "eq/io/frame_reader.hpp"
#include "eq/record.hpp"

namespace eq::app {
namespace {

// The record-stream engine of batch/.
using batch::count_lines;
using batch::image_path;
using batch::ImageField;
using batch::parse_image_fields;
using batch::Progress;
using batch::record_root;
using batch::RecordRun;
using batch::resolve_path;
using batch::run_in_order;
using batch::run_records;
using batch::worker_count;

struct ScoreTask {
  int number = 0;
  io::UndecodedFrame input;  // a PNG frame is decoded by the worker
};

}  // namespace

void ScoreOptions::validate() const {
  if (max_pixels < 1)
    throw UsageError("--max-pixels must be at least 1");
  if (batch.image_fields.size() > 1)
    throw UsageError("eq-score scores one image per record; give one --image-field");
}

int run_score(const ScoreOptions& o, std::FILE* out) {
  const int threads = worker_count(o.batch.jobs);
  const OrbitSpec spec = o.orbit.spec();
  std::vector<std::unique_ptr<Scorer>> scorers;
  for (int i = 0; i < threads; ++i)
    scorers.push_back(o.scoring.make());
  const io::Limits limits{static_cast<std::uint64_t>(o.max_pixels)};
  const std::optional<long> total =
      o.batch.total > 0 ? std::optional<long>(o.batch.total) : std::nullopt;

  auto transform_of = [&](const cv::Mat& image, int worker) {
    const Orbit orbit(image, spec);
    Scorer& scorer = *scorers[worker];
    return canonicalize(orbit, scorer.score(orbit), scorer, o.scoring.tie_tolerance);
  };

  if (o.batch.records) {
    const ImageField field = parse_image_fields(o.batch.image_fields).front();
    const std::string root = record_root(o.batch.root, o.input);
    RecordRun run;
    run.input = o.input;
    run.threads = threads;
    run.keep_going = o.batch.keep_going;
    run.total = total ? total : count_lines(o.input);
    return run_records(
        run,
        [&](action::Json& record, int worker) {
          const std::string name = image_path(record, field);
          io::Frame frame;
          try {
            frame = io::read_image_file(resolve_path(root, name), limits);
          } catch (const Error& e) {
            throw Error("the record's " + field.pointer.to_string() + ": " + e.what());
          }
          record["eq"] = to_json(transform_of(frame.image, worker));
          return action::dump_line(record);
        },
        out);
  }

  io::FrameReader reader(o.input, limits);
  Progress progress(true, total);
  const std::function<std::optional<ScoreTask>()> next = [&]() -> std::optional<ScoreTask> {
    auto frame = reader.next_undecoded();
    if (!frame)
      return std::nullopt;
    return ScoreTask{reader.frames_read(), std::move(*frame)};
  };
  const std::function<std::string(ScoreTask&, int)> work = [&](ScoreTask& task, int worker) {
    task.input.decode();
    nlohmann::json line = to_json(transform_of(task.input.frame.image, worker));
    line["frame"] = task.number;
    return line.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  };
  const std::function<void(std::string&)> emit = [&](std::string& line) {
    // Flushed per record: in a closed loop the next frame comes after this record is read.
    if (std::fwrite(line.data(), 1, line.size(), out) != line.size() || std::fflush(out) != 0)
      throw Error(std::string("writing output failed: ") + std::strerror(errno));
    progress.advance();
  };
  if (threads > 1)
    reader.allow_interrupt();
  run_in_order<ScoreTask, std::string>(threads, 2 * static_cast<std::size_t>(threads), next, work,
                                       emit, [&] { reader.interrupt(); });
  progress.finish();
  return kExitSuccess;
}

int score_main(int argc, char** argv) {
  CLI::App app{"Score every orbit element of each input frame; print one record per frame.",
               "eq-score"};
  ScoreOptions options;
  add_orbit_options(app, options.orbit);
  add_scorer_options(app, options.scoring);
  add_max_pixels_option(app, options.max_pixels);
  add_batch_options(app, options.batch);
  app.add_option("IMAGE", options.input,
                 "input image or frame stream, or with --records the record file (- for stdin)")
      ->type_name("");
  return run_tool(app, argc, argv, [&] {
    if (options.scoring.list)
      return (ScorerOptions::print_list(), 0);
    take_batch_records(options.batch, app, "IMAGE", options.input);
    validate_batch_options(options.batch, app, {});
    options.validate();
    return run_score(options);
  });
}

}  // namespace eq::app
