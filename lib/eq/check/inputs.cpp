#include "eq/check/inputs.hpp"

#include <algorithm>
#include <filesystem>
#include <optional>
#include <utility>

#include "eq/error.hpp"
#include "eq/io/frame_reader.hpp"
#include "eq/jsonl.hpp"

namespace eq::check {

void for_each_frame(const std::vector<std::string>& paths, const io::Limits& limits,
                    const std::function<void(const InputFrame&)>& visit) {
  if (std::count(paths.begin(), paths.end(), "-") > 1) {
    throw UsageError("standard input ('-') can be read only once");
  }
  for (const std::string& path : paths) {
    io::FrameReader reader(path, limits);
    std::optional<io::Frame> frame = reader.next();
    if (!frame)
      throw Error(reader.name() + " holds no image");
    std::optional<io::Frame> following = reader.next();
    const bool stream = following.has_value();
    for (int number = 1; frame; ++number) {
      visit({stream ? path + "#" + std::to_string(number) : path, frame->image});
      frame = std::exchange(following, std::nullopt);
      if (frame)
        following = reader.next();
    }
  }
}

std::string resolve_record_path(const std::string& path, const std::string& record_file,
                                const std::string& root) {
  const std::filesystem::path p(path);
  if (p.is_absolute())
    return path;
  if (!root.empty())
    return (std::filesystem::path(root) / p).string();
  if (record_file == "-")
    return path;
  return (std::filesystem::path(record_file).parent_path() / p).string();
}

std::optional<std::string> string_member(const nlohmann::json& record, const std::string& field) {
  const nlohmann::json::json_pointer pointer(field);
  if (!record.is_object() || !record.contains(pointer))
    return std::nullopt;
  const nlohmann::json& value = record.at(pointer);
  if (!value.is_string() || value.get<std::string>().empty())
    return std::nullopt;
  return value.get<std::string>();
}

cv::Mat read_image(const std::string& path, const io::Limits& limits) {
  io::FrameReader reader(path, limits);
  std::optional<io::Frame> frame = reader.next();
  if (!frame)
    throw Error(reader.name() + " holds no image");
  return frame->image;
}

void check_image_field(const std::string& field) {
  bool valid = !field.empty() && field[0] == '/';
  try {
    (void)nlohmann::json::json_pointer(field);
  } catch (const nlohmann::json::exception&) {
    valid = false;
  }
  if (!valid) {
    throw UsageError("--image-field must be a JSON Pointer such as '/image', not " + quote(field));
  }
}

void for_each_input(const InputSet& inputs, const io::Limits& limits,
                    const std::function<void(const InputFrame&)>& visit) {
  if (inputs.records == "-" && std::count(inputs.paths.begin(), inputs.paths.end(), "-") > 0)
    throw UsageError("standard input ('-') can be read only once");
  check_image_field(inputs.image_field);
  for_each_frame(inputs.paths, limits, visit);
  if (inputs.records.empty())
    return;
  JsonLinesReader reader(inputs.records);
  while (const std::optional<nlohmann::json> record = reader.next()) {
    const std::string where = reader.name() + " line " + std::to_string(reader.line());
    const std::optional<std::string> path = string_member(*record, inputs.image_field);
    if (!path) {
      throw Error(where + " has no image path at " + quote(inputs.image_field));
    }
    cv::Mat image;
    try {
      image = read_image(resolve_record_path(*path, inputs.records, inputs.root), limits);
    } catch (const Error& e) {
      throw Error(where + ": " + e.what());
    }
    visit({*path, image});
  }
}

}  // namespace eq::check
