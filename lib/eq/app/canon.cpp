#include "eq/app/canon.hpp"

#include <fstream>
#include <iterator>
#include <memory>
#include <optional>
#include <vector>

#include "eq/action/calibration.hpp"
#include "eq/action/schema.hpp"
#include "eq/app/run_tool.hpp"
#include "eq/app/shared_options.hpp"
#include "eq/batch/image_fields.hpp"
#include "eq/batch/ordered_pool.hpp"
#include "eq/batch/progress.hpp"
#include "eq/batch/record_stream.hpp"
#include "eq/canon.hpp"
#include "eq/error.hpp"
#include "eq/exit_status.hpp"
#include "eq/io/atomic_file.hpp"
#include "eq/io/frame_reader.hpp"
#include "eq/io/frame_writer.hpp"
#include "eq/io/output_path.hpp"
#include "eq/io/record_output.hpp"
#include "eq/jsonl.hpp"
#include "eq/record.hpp"
#include "eq/scores_input.hpp"

namespace eq::app {
namespace {

// The record-stream engine of batch/.
using batch::count_lines;
using batch::image_path;
using batch::ImageField;
using batch::output_name;
using batch::parse_image_fields;
using batch::Progress;
using batch::record_root;
using batch::RecordRun;
using batch::relative_name;
using batch::resolve_path;
using batch::run_in_order;
using batch::run_records;
using batch::worker_count;

// The whole of a small text file (a sidecar); throws eq::Error naming it.
std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in && !in.eof())
    throw Error("cannot read " + quote(path));
  return text;
}

std::vector<std::unique_ptr<Scorer>> make_scorers(const ScorerOptions& scoring, int threads) {
  std::vector<std::unique_ptr<Scorer>> scorers;
  for (int i = 0; i < threads; ++i)
    scorers.push_back(scoring.make());
  return scorers;
}

// --- frame streams ---

struct CanonTask {
  io::UndecodedFrame input;  // a PNG frame is decoded by the worker
  int number = 0;
  std::optional<TransformRecord> applied;     // --apply
  std::optional<std::vector<double>> scores;  // --scores
};

struct CanonicalFrame {
  std::string encoded;
  io::Format format = io::Format::png;
  std::string record_line;
};

int run_frames(const CanonOptions& o, int threads, std::FILE* out) {
  const OrbitSpec spec = o.orbit.spec();
  const io::Limits limits = o.output.limits();
  std::vector<std::unique_ptr<Scorer>> scorers;
  if (o.scores_path.empty() && o.apply_path.empty())
    scorers = make_scorers(o.scoring, threads);
  std::optional<ScoresInput> external;
  if (!o.scores_path.empty())
    external.emplace(o.scores_path, o.activations);
  std::optional<JsonLinesReader> applied;
  if (!o.apply_path.empty())
    applied.emplace(o.apply_path);
  std::optional<io::RecordOutput> records;
  if (!o.transform_out.empty())
    records.emplace(o.transform_out, "the transform records");
  // A file of records is committed before the last frame leaves (see the header), so that frame
  // is held back until the input ends; a stream of records travels with its frames.
  const bool hold_last_frame = records && !records->streaming();

  io::FrameReader reader(o.input, limits);
  io::FrameWriter writer(out);
  Progress progress(true, o.batch.total > 0 ? std::optional<long>(o.batch.total) : std::nullopt);

  const std::function<std::optional<CanonTask>()> next = [&]() -> std::optional<CanonTask> {
    auto frame = reader.next_undecoded();
    if (!frame)
      return std::nullopt;
    const int number = reader.frames_read();
    CanonTask task;
    // A task in flight holds its frame: a netpbm image (whose memory the reader reuses once
    // nobody holds it) or a PNG frame's encoded bytes, which the worker decodes.
    task.input = std::move(*frame);
    task.number = number;
    if (applied) {
      auto doc = applied->next();
      if (!doc)
        throw Error("the records of --apply end before frame " + std::to_string(number));
      task.applied = record_from_json(*doc);
    } else if (external) {
      task.scores = external->next(spec.group, number);
    }
    return task;
  };
  const std::function<CanonicalFrame(CanonTask&, int)> work = [&](CanonTask& task, int worker) {
    task.input.decode();
    const io::Frame& frame = task.input.frame;
    if (task.applied)
      check_fits(*task.applied, frame.image.size(), "frame " + std::to_string(task.number));
    TransformRecord record;
    OrbitSpec frame_spec = spec;
    if (task.applied) {
      record = *task.applied;
      frame_spec = record.spec;  // options given explicitly override the record's
      if (o.fill_given)
        frame_spec.fill = spec.fill;
      if (o.interpolation_given)
        frame_spec.interpolation = spec.interpolation;
      if (o.disk_mask_given)
        frame_spec.disk_mask = spec.disk_mask;
    }
    // A recorded transform is applied as recorded, shift included; it is not found again.
    const Orbit orbit = task.applied ? Orbit(frame.image, frame_spec, task.applied->shift)
                                     : Orbit(frame.image, frame_spec);
    if (!task.applied) {
      Scorer* scorer = scorers.empty() ? nullptr : scorers[worker].get();
      const auto scores = task.scores ? *task.scores : scorer->score(orbit);
      record = scorer ? canonicalize(orbit, scores, *scorer, o.scoring.tie_tolerance)
                      : canonicalize(orbit, scores, "external", o.scoring.tie_tolerance);
    }
    const cv::Mat& canonical = orbit.element(record.element);
    CanonicalFrame result;
    result.format = o.output.format_for(frame.format, canonical);
    io::encode(canonical, {result.format}, result.encoded);
    if (records)
      result.record_line = to_json(record).dump() + "\n";
    return result;
  };
  // With a file of records, the last canonical frame is held back until they are committed.
  std::optional<CanonicalFrame> pending;
  const std::function<void(CanonicalFrame&)> emit = [&](CanonicalFrame& frame) {
    if (records)
      records->write(frame.record_line);  // a stream's record n leaves before frame n
    if (hold_last_frame) {
      if (pending)
        writer.write_encoded(pending->encoded);
      pending = std::move(frame);
    } else {
      writer.write_encoded(frame.encoded);
    }
    progress.advance();
  };
  if (threads > 1)
    reader.allow_interrupt();
  run_in_order<CanonTask, CanonicalFrame>(threads, 2 * static_cast<std::size_t>(threads), next,
                                          work, emit, [&] { reader.interrupt(); });
  if (records)
    records->commit();
  if (pending)
    writer.write_encoded(pending->encoded);
  progress.finish();
  return kExitSuccess;
}

// --- record streams ---

struct EncodedImage {
  std::string name;  // under -O
  std::string bytes;
};

class RecordCanonicalizer {
 public:
  RecordCanonicalizer(const CanonOptions& o, int threads)
      : m_options(o),
        m_spec(o.orbit.spec()),
        m_limits(o.output.limits()),
        m_fields(parse_image_fields(o.batch.image_fields)),
        m_root(record_root(o.batch.root, o.input)),
        m_folder(o.batch.out_dir, o.batch.overwrite, o.batch.fsync) {
    if (!o.batch.schema.empty())
      m_schema = action::Schema::from_argument(o.batch.schema);
    m_schema.append(action::Schema::from_shorthands(o.batch.fields));
    m_scorers = make_scorers(o.scoring, threads);
  }

  std::string operator()(action::Json& record, int worker) {
    const std::string first_name = image_path(record, m_fields[0]);
    const std::string sidecar = sidecar_name(first_name);
    if (m_options.batch.resume) {
      if (auto line = finished(sidecar))
        return *line;
    }
    const io::Frame first = read(first_name, m_fields[0]);
    const Orbit orbit(first.image, m_spec);
    Scorer& scorer = *m_scorers[worker];
    const TransformRecord transform =
        canonicalize(orbit, scorer.score(orbit), scorer, m_options.scoring.tie_tolerance);

    std::vector<EncodedImage> images;
    images.push_back(encode(orbit.element(transform.element), first.format, first_name));
    for (std::size_t i = 1; i < m_fields.size(); ++i) {
      const std::string name = image_path(record, m_fields[i]);
      const io::Frame frame = read(name, m_fields[i]);
      check_fits(transform, frame.image.size(), "the record's " + m_fields[i].pointer.to_string());
      OrbitSpec spec = m_spec;
      if (m_fields[i].interpolation)
        spec.interpolation = *m_fields[i].interpolation;
      const Orbit other(frame.image, spec, transform.shift);  // moved as the first image was
      images.push_back(encode(other.element(transform.element), frame.format, name));
    }
    if (!m_schema.empty())
      record =
          m_schema.apply(record, action::frame_map_for(transform, true, m_schema.calibration()));
    for (std::size_t i = 0; i < m_fields.size(); ++i)
      m_fields[i].pointer.get(record, "the record") = images[i].name;
    record["eq"] = to_json(transform);
    const std::string line = action::dump_line(record);

    // --resume may replace what an interrupted run left: outputs without their sidecar.
    const bool replace = m_options.batch.resume;
    for (const auto& image : images)
      m_folder.write(image.name, image.bytes, replace);
    if (m_options.batch.resume)
      m_folder.write(sidecar, line + "\n", true);
    return line;
  }

 private:
  io::Frame read(const std::string& name, const ImageField& field) const {
    try {
      return io::read_image_file(resolve_path(m_root, name), m_limits);
    } catch (const Error& e) {
      throw Error("the record's " + field.pointer.to_string() + ": " + e.what());
    }
  }

  EncodedImage encode(const cv::Mat& image, io::Format input_format,
                      const std::string& input_name) const {
    EncodedImage encoded;
    const io::Format format = m_options.output.format_for(input_format, image);
    encoded.name = output_name(input_name, m_root, format);
    m_folder.prepare(encoded.name, m_options.batch.resume);  // refuse before any work is wasted
    io::encode(image, {format}, encoded.bytes);
    return encoded;
  }

  std::string sidecar_name(const std::string& first_name) const {
    // The input's name, so that it is known before the image is decoded.
    return relative_name(first_name, m_root) + ".eq.json";
  }

  // The output line a previous run left in the sidecar, when it and its images exist.
  std::optional<std::string> finished(const std::string& sidecar) const {
    if (!m_folder.exists(sidecar))
      return std::nullopt;
    std::string text = read_text_file(m_folder.dir() + "/" + sidecar);
    while (!text.empty() && (text.back() == '\n' || text.back() == '\r'))
      text.pop_back();
    const action::Json previous = action::parse_document(text, "the sidecar " + quote(sidecar));
    for (const auto& field : m_fields) {
      const auto* value =
          previous.is_object() ? &field.pointer.get(previous, "the sidecar") : nullptr;
      if (!value || !value->is_string() || !m_folder.exists(value->get<std::string>()))
        return std::nullopt;
    }
    return text;
  }

  const CanonOptions& m_options;
  OrbitSpec m_spec;
  io::Limits m_limits;
  std::vector<ImageField> m_fields;
  std::string m_root;
  io::OutputFolder m_folder;
  action::Schema m_schema;
  std::vector<std::unique_ptr<Scorer>> m_scorers;
};

int run_records_mode(const CanonOptions& o, int threads, std::FILE* out) {
  if (o.batch.out_dir.empty())
    throw UsageError("--records needs -O DIR, the folder for the canonical images");
  RecordCanonicalizer canonicalizer(o, threads);
  RecordRun run;
  run.input = o.input;
  run.threads = threads;
  run.keep_going = o.batch.keep_going;
  run.total = o.batch.total > 0 ? std::optional<long>(o.batch.total) : count_lines(o.input);
  return run_records(
      run, [&](action::Json& record, int worker) { return canonicalizer(record, worker); }, out);
}

}  // namespace

void CanonOptions::validate() const {
  if (activations && scores_path.empty())
    throw UsageError("--activations needs --scores");
  if (transform_out == "-")
    throw UsageError("-t - would mix records with the images on standard output; name a file");
  if ((scores_path == "-" || apply_path == "-") && input == "-") {
    throw UsageError("the images and the " +
                     std::string(scores_path == "-" ? "scores" : "records") +
                     " cannot both come from standard input");
  }
}

int run_canon(const CanonOptions& options, std::FILE* out) {
  const int threads = worker_count(options.batch.jobs);
  return options.batch.records ? run_records_mode(options, threads, out)
                               : run_frames(options, threads, out);
}

int canon_main(int argc, char** argv) {
  CLI::App app{"Write the canonical pose of each input frame and its transform record.",
               "eq-canon"};
  CanonOptions options;
  add_orbit_options(app, options.orbit);
  add_scorer_options(app, options.scoring);
  add_output_options(app, options.output);
  add_batch_options(app, options.batch);
  add_record_output_options(app, options.batch);
  // The old spelling of -s, kept for scripts (eq(7), "Options that mean one thing").
  app.add_option("--action-schema", options.batch.schema)->group("")->excludes("--schema");
  app.add_option("-t,--transform", options.transform_out,
                 "write the transform records (JSON Lines) here")
      ->type_name("FILE");
  app.add_option("--scores", options.scores_path,
                 "take scores from this JSON Lines file instead of -m")
      ->type_name("FILE");
  app.add_flag("--activations", options.activations,
               "the --scores are per-orientation activations");
  app.add_option("--apply", options.apply_path,
                 "turn each frame by these records instead of choosing")
      ->type_name("FILE")
      ->excludes("--scores");
  app.add_option("IMAGE", options.input,
                 "input image or frame stream, or with --records the record file (- for stdin)")
      ->type_name("");
  return run_tool(app, argc, argv, [&] {
    if (options.scoring.list)
      return (ScorerOptions::print_list(), 0);
    take_batch_records(options.batch, app, "IMAGE", options.input);
    options.fill_given = app.count("--fill") > 0;
    options.interpolation_given = app.count("--interp") > 0;
    options.disk_mask_given = app.count("--disk-mask") > 0;
    validate_batch_options(options.batch, app,
                           {"--transform", "--scores", "--activations", "--apply"});
    options.validate();
    return run_canon(options);
  });
}

}  // namespace eq::app
