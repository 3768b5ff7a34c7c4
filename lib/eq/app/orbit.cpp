#include "eq/app/orbit.hpp"

#include <filesystem>
#include <optional>

#include "eq/app/run_tool.hpp"
#include "eq/app/shared_options.hpp"
#include "eq/diagnostics.hpp"
#include "eq/error.hpp"
#include "eq/io/frame_reader.hpp"
#include "eq/io/frame_writer.hpp"
#include "eq/io/record_output.hpp"
#include "eq/jsonl.hpp"
#include "eq/orbit.hpp"
#include "eq/record.hpp"

namespace eq::app {

void OrbitToolOptions::validate() const {
  if (index_path == "-") {
    throw UsageError(
        "--index - would mix records with the images on standard output; "
        "name a file, or use -O DIR to get the index on standard output");
  }
  if (!index_path.empty() && !out_dir.empty())
    throw UsageError("--index and -O DIR cannot be used together (-O writes the index on stdout)");
  if (overwrite && out_dir.empty())
    throw UsageError("--overwrite needs -O DIR");
}

int run_orbit(const OrbitToolOptions& options, std::FILE* out) {
  options.validate();
  const OrbitSpec spec = options.orbit.spec();
  const io::Limits limits = options.output.limits();
  const std::filesystem::path folder(options.out_dir);
  if (!options.out_dir.empty() && !std::filesystem::is_directory(folder))
    throw Error("the output folder " + quote(options.out_dir) + " does not exist");
  std::optional<io::RecordOutput> index;  // a stream gets each record before its frame
  if (!options.index_path.empty())
    index.emplace(options.index_path, "the index");
  io::FrameReader reader(options.input, limits);
  io::FrameWriter writer(out);
  bool replaced = false;
  while (auto frame = reader.next()) {
    const Orbit o(frame->image, spec);
    for (int i = 0; i < o.size(); ++i) {
      const cv::Mat& element = o.element(i);
      const io::WriteOptions write{options.output.format_for(frame->format, element)};
      nlohmann::json line = to_json(make_record(spec, o.canvas(), i));
      line["frame"] = reader.frames_read();
      if (options.out_dir.empty()) {
        if (index)
          index->write(line.dump() + "\n");
        writer.write(element, write);
        continue;
      }
      const std::string name = "orbit-" + std::to_string(reader.frames_read()) + "-" +
                               std::to_string(i) + "." + io::to_string(write.format);
      const std::filesystem::path path = folder / name;
      if (!options.overwrite && !replaced && std::filesystem::exists(path)) {
        replaced = true;
        warn("replacing " + quote(path.string()) +
             " and the other orbit files already in the folder: add --overwrite (a later "
             "version will refuse to replace files without it)");
      }
      io::write_image_file(path.string(), element, write);
      line["path"] = name;
      write_json_line(line, out);
    }
  }
  if (index)
    index->commit();
  return 0;
}

int orbit_main(int argc, char** argv) {
  CLI::App app{"Write the orbit of each input frame under a group.", "eq-orbit"};
  OrbitToolOptions options;
  add_orbit_options(app, options.orbit);
  add_output_options(app, options.output);
  app.add_option("--index", options.index_path,
                 "write one transform record per element here (JSON Lines)")
      ->type_name("FILE");
  app.add_option("-O,--out-dir", options.out_dir,
                 "write the elements as files in this folder and the index on stdout")
      ->type_name("DIR")
      ->excludes("--index");
  add_overwrite_option(app, options.overwrite);
  app.add_option("IMAGE", options.input, "input image or frame stream (- for stdin)")
      ->type_name("");
  return run_tool(app, argc, argv, [&] { return run_orbit(options); });
}

}  // namespace eq::app
