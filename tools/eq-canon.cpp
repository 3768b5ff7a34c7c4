// eq-canon: the canonical pose of each frame, and the transform record that undoes it.
//
// Reads a frame stream, takes the orbit of each frame under the group, scores every element
// (a built-in scorer, or scores another program computed), and writes the best element, the
// canonical image, on stdout. The transform records go to -t FILE, one JSON line per frame.
// With --apply, frames are turned by given records instead (e.g. a height map with its colour
// image's transform).
//
// The record file is committed before the last frame is written, so that in a one-frame
// pipeline (eq-canon -t t.json | policy | eq-uncanon -t t.json) the record exists before the
// policy has seen its image.
#include <optional>

#include "eq/canon.hpp"
#include "eq/cli.hpp"
#include "eq/error.hpp"
#include "eq/io/atomic_file.hpp"
#include "eq/io/frame_reader.hpp"
#include "eq/io/frame_writer.hpp"
#include "eq/jsonl.hpp"
#include "eq/record.hpp"
#include "eq/scores_input.hpp"
#include "eq/tool_options.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Write the canonical pose of each input frame and its transform record.",
               "eq-canon"};
  eq::OrbitOptions orbit;
  eq::ScorerOptions scoring;
  eq::OutputOptions output;
  std::string transform_out, scores_path, apply_path, input = "-";
  bool activations = false;
  orbit.add_to(app);
  scoring.add_to(app);
  output.add_to(app);
  app.add_option("-t,--transform", transform_out, "write the transform records (JSON Lines) here");
  app.add_option("--scores", scores_path, "take scores from this JSON Lines file instead of -m");
  app.add_flag("--activations", activations, "the --scores are per-orientation activations");
  app.add_option("--apply", apply_path, "turn each frame by these records instead of choosing")
      ->excludes("--scores");
  app.add_option("IMAGE", input, "input image or frame stream (- for stdin)");

  return eq::run_tool(app, argc, argv, [&] {
    if (scoring.list)
      return (eq::ScorerOptions::print_list(), 0);
    if (activations && scores_path.empty())
      throw eq::UsageError("--activations needs --scores");
    if (transform_out == "-") {
      throw eq::UsageError(
          "-t - would mix records with the images on standard output; name a file");
    }
    if ((scores_path == "-" || apply_path == "-") && input == "-") {
      throw eq::UsageError("the images and the " +
                           std::string(scores_path == "-" ? "scores" : "records") +
                           " cannot both come from standard input");
    }
    const eq::OrbitSpec spec = orbit.spec();
    const eq::io::Limits limits = output.limits();
    auto scorer = scores_path.empty() && apply_path.empty() ? scoring.make() : nullptr;
    std::optional<eq::ScoresInput> external;
    if (!scores_path.empty())
      external.emplace(scores_path, activations);
    std::optional<eq::JsonLinesReader> applied;
    if (!apply_path.empty())
      applied.emplace(apply_path);
    std::optional<eq::io::AtomicFile> records;
    if (!transform_out.empty())
      records.emplace(transform_out);

    eq::io::FrameReader reader(input, limits);
    eq::io::FrameWriter writer(stdout);
    std::string pending;  // the last canonical frame, encoded, held back until the records are
    eq::io::Format pending_format = eq::io::Format::png;
    bool have_pending = false;
    while (auto frame = reader.next()) {
      const int number = reader.frames_read();
      eq::TransformRecord record;
      eq::OrbitSpec frame_spec = spec;
      if (applied) {
        auto doc = applied->next();
        if (!doc)
          throw eq::Error("the records of --apply end before frame " + std::to_string(number));
        record = eq::record_from_json(*doc);
        eq::check_fits(record, frame->image.size(), "frame " + std::to_string(number));
        frame_spec = record.spec;  // options given explicitly override the record's
        if (app.count("--fill"))
          frame_spec.fill = spec.fill;
        if (app.count("--interp"))
          frame_spec.interpolation = spec.interpolation;
        if (app.count("--disk-mask"))
          frame_spec.disk_mask = spec.disk_mask;
      }
      const eq::Orbit o(frame->image, frame_spec);
      if (!applied) {
        const auto scores = external ? external->next(spec.group, number) : scorer->score(o);
        record = eq::canonicalize(o, scores, external ? "external" : scorer->name(),
                                  scoring.tie_tolerance);
      }
      const cv::Mat& canonical = o.element(record.element);
      if (have_pending)
        writer.write_encoded(pending, pending_format);
      pending_format = output.format_for(frame->format, canonical);
      eq::io::encode(canonical, {pending_format}, pending);
      have_pending = true;
      if (records)
        records->write(eq::to_json(record).dump() + "\n");
    }
    if (records)
      records->commit();
    if (have_pending)
      writer.write_encoded(pending, pending_format);
    return 0;
  });
}
