#pragma once
// The upright training images of eq-fit: a folder, a frame stream or a record stream.
//
//   folder   every regular file of the folder whose name does not start with '.', in byte
//            order of the names; each file may hold a stream of frames (io::FrameReader), and
//            every frame is one image.
//   stream   a file, or standard input for "-", read as a frame stream.
//   records  JSON Lines, one object per image with a string "image": the image's path,
//            relative to `root` when given, else to the record file's folder (the current
//            folder for records on standard input). Other keys are ignored.
//   dataset  every step's image of one image key in HDF5 demonstration files or RLDS shards
//            (io/dataset_images.hpp: the readers eq-dataset uses, in the dataset plug-in).
// Images are visited one at a time, in order, and not kept.

#include <functional>
#include <opencv2/core.hpp>
#include <string>

#include "eq/io/dataset_images.hpp"
#include "eq/io/frame.hpp"

namespace eq {

struct FitInputs {
  std::string images = "-";      // a folder or a frame stream, when `records` is empty
  std::string records;           // a record stream (JSON Lines), or empty
  std::string root;              // the folder record paths are relative to, or empty
  io::DatasetSelection dataset;  // used when its format is not empty
};

// Calls `visit(image, label)` for every image ("folder/name.png", "stream.pgm#3",
// "records.jsonl line 4", "'x.hdf5' data/demo_0 step 3"). Throws eq::Error naming the input for a
// missing folder, an unreadable image or a bad record, and when there is no image at all.
void for_each_training_image(const FitInputs& inputs, const io::Limits& limits,
                             const std::function<void(const cv::Mat&, const std::string&)>& visit);

}  // namespace eq
