#pragma once
// The C interface of the dataset plug-in, eq_datasets.so (eq_datasets.cpp): the images of
// datasets in their own formats (HDF5 image datasets, RLDS image features), read one step at a
// time by lib/eq/dataset/'s readers (hdf5_images.hpp, rlds_images.hpp), the ones eq-dataset
// uses.
//
// eq-fit reads datasets through it (eq/io/dataset_images.hpp) rather than linking libhdf5 and
// protobuf: they bring about 35 shared libraries (libcurl, GnuTLS, Kerberos, ...) and cost
// about 20 ms of start-up to every run, dataset or not. The plug-in and the program link the
// same libopencv_core, so a cv::Mat crosses the boundary as it is. No function throws.
//
// Lifetimes: a source lives from eq_datasets_open to eq_datasets_close; it is not thread-safe.

#include <cstdint>

namespace cv {
class Mat;
}

namespace eq::plugin {

constexpr int kDatasetsAbiVersion = 1;

struct DatasetSource;  // opaque: one format's reader over a list of files

enum DatasetStatus : int {
  kDatasetPixels = 0,    // `image` holds the step's H x W image of C 8-bit channels (HDF5)
  kDatasetEncoded = 1,   // `image` holds the step's encoded image, 1 x N bytes (RLDS)
  kDatasetEnd = 2,       // no more steps
  kDatasetFailed = 3,    // `message` says why
  kDatasetTooLarge = 4,  // the step's image has more than `max_pixels` pixels: width, height
};

struct DatasetStep {
  int status = kDatasetFailed;
  std::uint64_t width = 0;  // the image's size, for kDatasetTooLarge
  std::uint64_t height = 0;
  char label[1024] = {};    // the step's place: "'x.hdf5' data/demo_0 step 3"
  char message[1024] = {};  // for kDatasetFailed, one line
};

extern "C" {
// The plug-in's kDatasetsAbiVersion; the loader refuses a plug-in of another version.
int eq_datasets_abi_version();
// A reader of image `key` over the `count` files at `files`, in order, taking steps 0, N, 2N,
// ... (N = `every`) of each demo or episode. Returns nullptr with `message` filled for a format
// that is not built in (its library was missing at build time); the files are opened by
// eq_datasets_next.
DatasetSource* eq_datasets_open(const char* format, const char* const* files, int count,
                                const char* key, int every, DatasetStep* message);
// The next step into `image` and `step`; an HDF5 image of more than `max_pixels` pixels is
// not read (kDatasetTooLarge; RLDS images are checked by their decoder).
void eq_datasets_next(DatasetSource* source, std::uint64_t max_pixels, cv::Mat* image,
                      DatasetStep* step);
// Frees a source from eq_datasets_open (nullptr is ignored).
void eq_datasets_close(DatasetSource* source);
}

using DatasetsAbiVersionFn = int (*)();
using DatasetsOpenFn = DatasetSource* (*)(const char*, const char* const*, int, const char*, int,
                                          DatasetStep*);
using DatasetsNextFn = void (*)(DatasetSource*, std::uint64_t, cv::Mat*, DatasetStep*);
using DatasetsCloseFn = void (*)(DatasetSource*);

}  // namespace eq::plugin
