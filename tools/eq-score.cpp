// eq-score: the score of every orbit element of each frame, and the element a canonicalizer
// would choose, as one transform record per frame (JSON Lines on stdout).
#include "eq/canon.hpp"
#include "eq/cli.hpp"
#include "eq/error.hpp"
#include "eq/io/frame_reader.hpp"
#include "eq/jsonl.hpp"
#include "eq/record.hpp"
#include "eq/tool_options.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Score every orbit element of each input frame; print one record per frame.",
               "eq-score"};
  eq::OrbitOptions orbit;
  eq::ScorerOptions scoring;
  long long max_pixels = static_cast<long long>(eq::io::Limits{}.max_pixels);
  std::string input = "-";
  orbit.add_to(app);
  scoring.add_to(app);
  app.add_option("--max-pixels", max_pixels, "refuse frames of more pixels")->capture_default_str();
  app.add_option("IMAGE", input, "input image or frame stream (- for stdin)");

  return eq::run_tool(app, argc, argv, [&] {
    if (scoring.list)
      return (eq::ScorerOptions::print_list(), 0);
    const eq::OrbitSpec spec = orbit.spec();
    auto scorer = scoring.make();
    if (max_pixels < 1)
      throw eq::UsageError("--max-pixels must be at least 1");
    eq::io::FrameReader reader(input, {static_cast<std::uint64_t>(max_pixels)});
    while (auto frame = reader.next()) {
      const eq::Orbit o(frame->image, spec);
      const auto record =
          eq::canonicalize(o, scorer->score(o), scorer->name(), scoring.tie_tolerance);
      nlohmann::json line = eq::to_json(record);
      line["frame"] = reader.frames_read();
      eq::write_json_line(line);
    }
    return 0;
  });
}
