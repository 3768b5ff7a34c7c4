#pragma once
// Training images from datasets in their own formats (eq-fit --dataset, eq-fit(1)): every
// step's image of one image key of HDF5 demonstration files (LIBERO, robomimic:
// data/demo_<i>/KEY, T x H x W x C uint8) or of RLDS TFRecord shards (the encoded images of a
// feature, "steps/observation/image"), read by the readers eq-dataset uses
// (lib/eq/dataset/hdf5_images.hpp, rlds_images.hpp) inside the dataset plug-in eq_datasets.so
// (eq/plugin/dataset_abi.hpp), which is loaded on the first call: a tool that reads no dataset
// neither links nor loads libhdf5 and protobuf.
//
// Each image is visited as a frame of the same image would be: an RLDS image is decoded by
// io::decode_image (PNG, JPEG and the rest, as a frame stream's), an HDF5 image is taken in the
// file's channel order (RGB for LIBERO, as the PNG of the same pixels decodes), and both are
// checked against `limits` and the frame types of eq(7). One step's image is in memory at a
// time (an RLDS episode's record while its steps are read).

#include <functional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "eq/io/frame.hpp"

namespace eq::io {

constexpr const char* kDatasetsPluginName = "eq_datasets.so";

struct DatasetSelection {
  std::string format;              // "hdf5" or "rlds"
  std::string key;                 // the image dataset below each demo, or the image feature
  std::vector<std::string> files;  // HDF5 files or TFRecord shards, read in this order
  int every = 1;                   // steps 0, N, 2N, ... of each demo or episode
};

// Calls `visit(image, label)` for every step's image ("'x.hdf5' data/demo_0 step 3",
// "'x.tfrecord' record 2 step 3 'steps/observation/image'"); returns how many there were.
// Throws eq::Error (one line) when the plug-in cannot be loaded or lacks the format, and for a
// file, demo, episode or image that cannot be read (naming it, as eq-dataset does).
long for_each_dataset_image(const DatasetSelection& selection, const Limits& limits,
                            const std::function<void(const cv::Mat&, const std::string&)>& visit);

}  // namespace eq::io
