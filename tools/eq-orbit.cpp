// eq-orbit: the orbit of each frame under a group, as a frame stream (|G| frames per input
// frame, in element order) or as files in a folder, with an index of transform records.
#include <filesystem>

#include "eq/cli.hpp"
#include "eq/error.hpp"
#include "eq/io/frame_reader.hpp"
#include "eq/io/frame_writer.hpp"
#include "eq/io/record_output.hpp"
#include "eq/jsonl.hpp"
#include "eq/record.hpp"
#include "eq/tool_options.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Write the orbit of each input frame under a group.", "eq-orbit"};
  eq::OrbitOptions orbit;
  eq::OutputOptions output;
  std::string index_path, out_dir, input = "-";
  orbit.add_to(app);
  output.add_to(app);
  app.add_option("--index", index_path, "write one transform record per element here (JSON Lines)");
  app.add_option("-O,--out-dir", out_dir,
                 "write the elements as files in this folder and the index on stdout")
      ->excludes("--index");
  app.add_option("IMAGE", input, "input image or frame stream (- for stdin)");

  return eq::run_tool(app, argc, argv, [&] {
    if (index_path == "-") {
      throw eq::UsageError(
          "--index - would mix records with the images on standard output; "
          "name a file, or use -O DIR to get the index on standard output");
    }
    const eq::OrbitSpec spec = orbit.spec();
    const eq::io::Limits limits = output.limits();
    if (!out_dir.empty() && !std::filesystem::is_directory(out_dir)) {
      throw eq::Error("the output folder " + eq::quote(out_dir) + " does not exist");
    }
    std::optional<eq::io::RecordOutput> index;  // a stream gets each record before its frame
    if (!index_path.empty())
      index.emplace(index_path, "the index");
    eq::io::FrameReader reader(input, limits);
    eq::io::FrameWriter writer(stdout);
    while (auto frame = reader.next()) {
      const eq::Orbit o(frame->image, spec);
      for (int i = 0; i < o.size(); ++i) {
        const cv::Mat& element = o.element(i);
        const eq::io::WriteOptions options{output.format_for(frame->format, element)};
        nlohmann::json line = eq::to_json(eq::make_record(spec, o.canvas(), i));
        line["frame"] = reader.frames_read();
        if (out_dir.empty()) {
          if (index)
            index->write(line.dump() + "\n");
          writer.write(element, options);
          continue;
        }
        const std::string name = "orbit-" + std::to_string(reader.frames_read()) + "-" +
                                 std::to_string(i) + "." + eq::io::to_string(options.format);
        eq::io::write_image_file((std::filesystem::path(out_dir) / name).string(), element,
                                 options);
        line["path"] = name;
        eq::write_json_line(line);
      }
    }
    if (index)
      index->commit();
    return 0;
  });
}
