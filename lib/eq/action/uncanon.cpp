#include "eq/action/uncanon.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <optional>

#include "eq/action/calibration.hpp"
#include "eq/action/document_reader.hpp"
#include "eq/action/presets.hpp"
#include "eq/action/schema.hpp"
#include "eq/action/transform_list.hpp"
#include "eq/diagnostics.hpp"
#include "eq/error.hpp"
#include "eq/frame_echo.hpp"
#include "eq/io/frame_reader.hpp"
#include "eq/io/record_output.hpp"

namespace eq::action {
namespace {

void write_line(const Json& action, std::FILE* out) {
  const std::string line = dump_line(action) + "\n";
  // Flushed per line: a policy in a loop waits for each action.
  if (std::fwrite(line.data(), 1, line.size(), out) != line.size() || std::fflush(out) != 0) {
    throw Error(std::string("writing output failed: ") + std::strerror(errno));
  }
}

cv::Mat read_heightmap(const std::string& path) {
  if (path.empty()) {
    return {};
  }
  io::Frame frame = io::read_image_file(path);
  if (frame.image.channels() != 1) {
    throw Error("the heightmap " + quote(path) + " must have 1 channel, not " +
                std::to_string(frame.image.channels()));
  }
  return frame.image;
}

// "/actions/0/1 = 1.0234, /actions/2/0 = -1.1"
std::string out_of_bounds_text(const std::vector<OutOfBounds>& list) {
  std::string text;
  for (const auto& o : list) {
    text += (text.empty() ? "" : ", ") + o.path + " = " + show(Json(o.value));
  }
  return text;
}

}  // namespace

Schema read_schema(const UncanonOptions& options) {
  Schema schema;
  std::string needs;
  if (!options.world.preset.empty()) {
    const PresetInfo& preset = find_preset(options.world.preset);
    schema = Schema::from_json(parse_document(preset.schema, "the preset " + quote(preset.name)),
                               "the preset " + quote(preset.name));
    needs = preset.needs;
  }
  if (!options.schema.empty()) {
    schema.append(Schema::from_argument(options.schema));
  }
  schema.append(Schema::from_shorthands(options.fields));
  if (schema.empty()) {
    throw UsageError("no fields to map: give --preset NAME, -s SCHEMA or -f POINTER=TYPE");
  }
  if (schema.needs_world() && !schema.calibration()) {
    throw UsageError(!needs.empty() ? needs
                                    : "the schema's world fields need the pixel-to-world "
                                      "calibration: add a \"calibration\" to the schema");
  }
  if (schema.needs_bounds()) {
    if (options.world.bounds.empty()) {
      throw UsageError(
          "the schema's normalisation needs bounds: give --bounds FILE (for "
          "OpenVLA-OFT, its dataset_statistics.json)");
    }
    schema.set_bounds(read_bounds_file(options.world.bounds, options.world.bounds_key),
                      "the bounds " + quote(options.world.bounds));
  } else if (!options.world.bounds.empty()) {
    throw UsageError(
        "--bounds is for a normalisation without bounds of its own (as in --preset "
        "openvla-libero); this schema has none");
  }
  if (!options.world.bounds_key.empty() && options.world.bounds.empty()) {
    throw UsageError("--bounds-key needs --bounds FILE");
  }
  return schema;
}

void uncanon(const UncanonOptions& options, std::FILE* out) {
  Schema schema = read_schema(options);
  if (options.transform == "-" && options.input == "-") {
    throw UsageError("the transform and the actions cannot both come from standard input");
  }
  if (!options.world.map_dir.empty() && !std::filesystem::is_directory(options.world.map_dir)) {
    throw Error("the map folder " + quote(options.world.map_dir) + " is not a directory");
  }
  const cv::Mat heightmap = read_heightmap(options.world.heightmap);
  const Calibration* calibration = schema.calibration();
  if (calibration && !calibration->approximation.empty() && schema.needs_world()) {
    warn("the world map is an approximation: " + calibration->approximation +
         " (actions are marked \"eq_approximate\": true)");
  }
  // A stream of records (a FIFO, a pipe: eq-canon -t writes one record as each frame leaves)
  // is opened now, which meets eq-canon opening it, and read one record per action. A file is
  // read when the first action arrives, not before: in a one-frame pipeline (eq-canon -t t.json
  // | policy | eq-uncanon -t t.json) eq-canon commits t.json before the policy sees its image,
  // so it exists by the time the policy has answered.
  std::optional<TransformStream> stream;
  if (options.transform != "-" && io::is_stream_path(options.transform)) {
    stream.emplace(options.transform,
                   io::is_stream_path(options.input == "-" ? "/dev/stdin" : options.input));
  }
  std::optional<TransformList> transforms;

  DocumentReader actions(options.input, "");
  if (stream) {
    actions.expect_lines();  // one action per frame, each on its line
  }
  std::size_t n = 0;
  for (;; ++n) {
    std::optional<Json> action;
    try {
      action = actions.next();
    } catch (const Error& e) {
      if (!stream) {
        throw;
      }
      throw Error("frame " + std::to_string(n + 1) + ": " + e.what());
    }
    if (!action) {
      break;
    }
    // A policy that echoes its frame is checked exactly: its answer says which frame it is for.
    if (const std::optional<long long> echo = take_frame_echo(*action, actions.where())) {
      check_frame_echo(*echo, static_cast<long long>(n + 1), actions.where(), "the policy");
    }
    if (!stream && !transforms) {
      transforms.emplace(TransformList::read(options.transform));
    }
    const TransformRecord& record = stream ? stream->for_action(n, actions.where())
                                           : transforms->for_action(n, actions.where());
    FrameMap map = frame_map_for(record, options.inverse, calibration);
    map.heightmap = heightmap.empty() ? nullptr : &heightmap;
    map.map_folder = options.world.map_dir;
    try {
      ApplyReport report;
      Json mapped = schema.apply(*action, map, report);
      if (!report.out_of_bounds.empty()) {
        warn(actions.where() + ": out of bounds after mapping, not clipped: " +
             out_of_bounds_text(report.out_of_bounds));
        if (mapped.is_object()) {
          Json list = Json::array();
          for (const auto& o : report.out_of_bounds) {
            list.push_back(Json{{"path", o.path}, {"value", o.value}});
          }
          mapped["eq_out_of_bounds"] = list;
        }
      }
      if (calibration && !calibration->approximation.empty() && schema.needs_world() &&
          mapped.is_object()) {
        mapped["eq_approximate"] = true;
      }
      // Before this action leaves: in a closed loop the next frame is sent only after it, so a
      // next action already waiting now came before its frame (TransformStream).
      if (stream && actions.line_waiting()) {
        stream->next_action_waiting(n);
      }
      write_line(mapped, out);
    } catch (const Error& e) {
      throw Error(actions.where() + ": " + e.what());
    }
  }
  if (stream) {
    stream->finish(n);
  }
}

}  // namespace eq::action
