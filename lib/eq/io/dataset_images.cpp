#include "eq/io/dataset_images.hpp"

#include <memory>

#include "eq/error.hpp"
#include "eq/io/codec.hpp"
#include "eq/io/frame_reader.hpp"
#include "eq/plugin/dataset_abi.hpp"
#include "eq/plugin_library.hpp"

namespace eq::io {
namespace {

struct DatasetsPlugin {
  std::string problem;
  plugin::DatasetsOpenFn open = nullptr;
  plugin::DatasetsNextFn next = nullptr;
  plugin::DatasetsCloseFn close = nullptr;

  bool loaded() const { return open != nullptr; }
};

const DatasetsPlugin& datasets_plugin() {
  static const DatasetsPlugin plugin = [] {
    const PluginLibrary library = open_plugin(
        kDatasetsPluginName, "dataset", "eq_datasets_abi_version", plugin::kDatasetsAbiVersion,
        {"eq_datasets_open", "eq_datasets_next", "eq_datasets_close"}, plugin_search_path());
    DatasetsPlugin loaded;
    loaded.problem = library.problem;
    if (library.loaded()) {
      loaded.open = reinterpret_cast<plugin::DatasetsOpenFn>(library.symbol("eq_datasets_open"));
      loaded.next = reinterpret_cast<plugin::DatasetsNextFn>(library.symbol("eq_datasets_next"));
      loaded.close = reinterpret_cast<plugin::DatasetsCloseFn>(library.symbol("eq_datasets_close"));
    }
    return loaded;
  }();
  return plugin;
}

}  // namespace

long for_each_dataset_image(const DatasetSelection& selection, const Limits& limits,
                            const std::function<void(const cv::Mat&, const std::string&)>& visit) {
  const DatasetsPlugin& plugin = datasets_plugin();
  if (!plugin.loaded())
    throw Error("cannot read the " + selection.format + " dataset: " + plugin.problem);
  std::vector<const char*> files;
  for (const auto& file : selection.files)
    files.push_back(file.c_str());
  plugin::DatasetStep step;
  const std::unique_ptr<plugin::DatasetSource, plugin::DatasetsCloseFn> source(
      plugin.open(selection.format.c_str(), files.data(), static_cast<int>(files.size()),
                  selection.key.c_str(), selection.every, &step),
      plugin.close);
  if (!source)
    throw Error(step.message);
  long images = 0;
  cv::Mat image;
  for (;;) {
    plugin.next(source.get(), limits.max_pixels, &image, &step);
    if (step.status == plugin::kDatasetEnd)
      return images;
    if (step.status == plugin::kDatasetFailed)
      throw Error(step.message);
    const std::string label = step.label;
    if (step.status == plugin::kDatasetTooLarge) {
      check_pixel_limit(step.width, step.height, limits, label);
      throw Error(label + " is too large");  // not reached: the check throws
    }
    if (step.status == plugin::kDatasetEncoded) {
      const ByteSpan bytes(image.data, image.total());
      visit(decode_image(bytes, limits, label).image, label);
    } else {
      check_pixel_limit(static_cast<std::uint64_t>(image.cols),
                        static_cast<std::uint64_t>(image.rows), limits, label);
      check_frame_type(image, label);
      visit(image, label);
    }
    ++images;
  }
}

}  // namespace eq::io
