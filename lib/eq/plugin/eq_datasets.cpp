// eq_datasets.so: lib/eq/dataset/'s step readers (HDF5 image datasets, RLDS image features)
// behind the C interface of dataset_abi.hpp, loaded by eq-fit only when it reads a dataset.
#include <cstdio>
#include <exception>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "eq/plugin/dataset_abi.hpp"
#ifdef EQ_DATASET_HDF5
#include "eq/dataset/hdf5_images.hpp"
#endif
#ifdef EQ_DATASET_RLDS
#include "eq/dataset/rlds_images.hpp"
#endif

namespace eq::plugin {

struct DatasetSource {
#ifdef EQ_DATASET_HDF5
  std::unique_ptr<dataset::Hdf5ImageSource> hdf5;
#endif
#ifdef EQ_DATASET_RLDS
  std::unique_ptr<dataset::RldsImageSource> rlds;
#endif
};

namespace {

void set_text(char (&out)[1024], const std::string& text) {
  std::snprintf(out, sizeof out, "%s", text.c_str());
}

}  // namespace

extern "C" {

__attribute__((visibility("default"))) int eq_datasets_abi_version() {
  return kDatasetsAbiVersion;
}

__attribute__((visibility("default"))) DatasetSource* eq_datasets_open(const char* format,
                                                                       const char* const* files,
                                                                       int count, const char* key,
                                                                       int every,
                                                                       DatasetStep* message) {
  *message = DatasetStep{};
  try {
    const std::string name = format;
    const std::vector<std::string> paths(files, files + count);
    auto source = std::make_unique<DatasetSource>();
#ifdef EQ_DATASET_HDF5
    if (name == "hdf5") {
      H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors are ours to report, in one line
      source->hdf5 = std::make_unique<dataset::Hdf5ImageSource>(paths, key, every);
      return source.release();
    }
#endif
#ifdef EQ_DATASET_RLDS
    if (name == "rlds") {
      source->rlds = std::make_unique<dataset::RldsImageSource>(paths, key, every);
      return source.release();
    }
#endif
    set_text(message->message, "the dataset plug-in was built without the format '" + name +
                                   "' (its library was missing at build time)");
  } catch (const std::exception& e) {
    set_text(message->message, e.what());
  }
  return nullptr;
}

__attribute__((visibility("default"))) void eq_datasets_next(DatasetSource* source,
                                                             std::uint64_t max_pixels,
                                                             cv::Mat* image, DatasetStep* step) {
  *step = DatasetStep{};
  try {
    std::string label;
#ifdef EQ_DATASET_HDF5
    if (source->hdf5) {
      cv::Size size;
      if (!source->hdf5->upcoming(size)) {
        step->status = kDatasetEnd;
      } else if (static_cast<std::uint64_t>(size.width) * static_cast<std::uint64_t>(size.height) >
                 max_pixels) {
        step->status = kDatasetTooLarge;  // not allocated: the caller says what is wrong
        step->width = static_cast<std::uint64_t>(size.width);
        step->height = static_cast<std::uint64_t>(size.height);
        label = source->hdf5->upcoming_label();
      } else {
        step->status = source->hdf5->next(*image, label) ? kDatasetPixels : kDatasetEnd;
      }
    }
#endif
#ifdef EQ_DATASET_RLDS
    if (source->rlds) {
      std::string encoded;
      if (source->rlds->next(encoded, label)) {
        cv::Mat(1, static_cast<int>(encoded.size()), CV_8U, encoded.data()).copyTo(*image);
        step->status = kDatasetEncoded;
      } else {
        step->status = kDatasetEnd;
      }
    }
#endif
    set_text(step->label, label);
  } catch (const std::exception& e) {
    step->status = kDatasetFailed;
    set_text(step->message, e.what());
  }
}

__attribute__((visibility("default"))) void eq_datasets_close(DatasetSource* source) {
  delete source;
}

}  // extern "C"

}  // namespace eq::plugin
