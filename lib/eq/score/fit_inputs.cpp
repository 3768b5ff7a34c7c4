#include "eq/score/fit_inputs.hpp"

#include <algorithm>
#include <filesystem>
#include <vector>

#include "eq/error.hpp"
#include "eq/io/frame_reader.hpp"
#include "eq/jsonl.hpp"

namespace eq {
namespace {

namespace fs = std::filesystem;

using Visit = std::function<void(const cv::Mat&, const std::string&)>;

// Every frame of one file or stream; returns how many there were.
long visit_stream(const std::string& path, const std::string& label, const io::Limits& limits,
                  const Visit& visit) {
  io::FrameReader reader(path, limits);
  long frames = 0;
  while (auto frame = reader.next()) {
    ++frames;
    visit(frame->image, label + "#" + std::to_string(frames));
  }
  return frames;
}

long visit_folder(const std::string& folder, const io::Limits& limits, const Visit& visit) {
  std::vector<std::string> names;
  std::error_code error;
  for (fs::directory_iterator it(folder, error), end; !error && it != end; it.increment(error)) {
    const std::string name = it->path().filename().string();
    if (!name.empty() && name[0] != '.' && it->is_regular_file())
      names.push_back(name);
  }
  if (error)
    throw Error("cannot read the folder " + quote(folder) + ": " + error.message());
  std::sort(names.begin(), names.end());
  long images = 0;
  for (const std::string& name : names) {
    const std::string path = (fs::path(folder) / name).string();
    const long frames = visit_stream(path, path, limits, visit);
    if (frames == 0)
      throw Error(quote(path) + " holds no image");
    images += frames;
  }
  return images;
}

long visit_records(const FitInputs& inputs, const io::Limits& limits, const Visit& visit) {
  JsonLinesReader reader(inputs.records);
  long images = 0;
  while (const auto record = reader.next()) {
    const std::string where = reader.name() + " line " + std::to_string(reader.line());
    if (!record->is_object() || !record->contains("image") || !(*record)["image"].is_string() ||
        (*record)["image"].get<std::string>().empty()) {
      throw Error(where + " has no \"image\" path: " + record->dump().substr(0, 80));
    }
    const fs::path image((*record)["image"].get<std::string>());
    fs::path path = image;
    if (image.is_relative()) {
      if (!inputs.root.empty())
        path = fs::path(inputs.root) / image;
      else if (inputs.records != "-")
        path = fs::path(inputs.records).parent_path() / image;
    }
    try {
      io::FrameReader frames(path.string(), limits);
      auto frame = frames.next();
      if (!frame)
        throw Error(frames.name() + " holds no image");
      ++images;
      visit(frame->image, where);
    } catch (const UsageError&) {
      throw;
    } catch (const Error& e) {
      throw Error(where + ": " + e.what());
    }
  }
  return images;
}

}  // namespace

void for_each_training_image(const FitInputs& inputs, const io::Limits& limits,
                             const Visit& visit) {
  long images = 0;
  std::string what;
  if (!inputs.dataset.format.empty()) {
    images = io::for_each_dataset_image(inputs.dataset, limits, visit);
    const auto& files = inputs.dataset.files;
    what = files.size() == 1
               ? quote(files[0])
               : "the " + std::to_string(files.size()) + " " + inputs.dataset.format + " files";
    if (images == 0)
      throw Error(what + (files.size() == 1 ? " holds" : " hold") + " no image " +
                  quote(inputs.dataset.key) + " to fit on");
  } else if (!inputs.records.empty()) {
    images = visit_records(inputs, limits, visit);
    what = inputs.records == "-" ? "standard input" : quote(inputs.records);
  } else if (inputs.images != "-" && fs::is_directory(inputs.images)) {
    images = visit_folder(inputs.images, limits, visit);
    what = "the folder " + quote(inputs.images);
  } else {
    images = visit_stream(inputs.images, inputs.images, limits, visit);
    what = inputs.images == "-" ? "standard input" : quote(inputs.images);
  }
  if (images == 0)
    throw Error(what + " holds no image to fit on");
}

}  // namespace eq
