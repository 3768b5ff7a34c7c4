#pragma once
// The image datasets of LIBERO and robomimic HDF5 files, read one step at a time: shared by
// eq-dataset hdf5 (hdf5.cpp, which also writes them) and eq-fit --dataset hdf5 (through the
// dataset plug-in, eq/plugin/dataset_abi.hpp).
//
// A file holds demonstrations data/demo_<i>; an image dataset of a demo, such as
// obs/agentview_rgb, is T x H x W x C (or T x H x W) of 8-bit samples, C from 1 to 4, one
// image per step in the file's channel order (RGB for LIBERO). A step is read as one hyperslab
// into an H x W cv::Mat of C channels, through a chunk cache that holds the chunks one step
// touches (hdf5_step_access), so that memory is one step's image (and its chunks) whatever
// the dataset's size. Messages name the file and the place: "'x.hdf5' data/demo_1/obs/rgb is
// 3 x 24 x 24 of other than 8-bit samples: ...". Not thread-safe (libhdf5 is not): callers
// that read from several threads hold one lock around every call.

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "eq/dataset/hdf5_handle.hpp"

namespace eq::dataset {

// The file access properties of the step-wise readers and writers: no sieve buffer (a step of
// a contiguous dataset is one block, read or written in one call; through the 64 kB sieve,
// writing a step first read the block around it back, 17 % of the time of a LIBERO file).
Hdf5Id hdf5_stepwise_file_access();

// Opens `path` read-only with those properties. Throws eq::Error for a file that is not HDF5
// ("cannot open 'x' as an HDF5 file (cut short or not HDF5)") or has no group "data".
Hdf5Id hdf5_open_demonstrations(const std::string& path, hid_t access);

// The demo groups of data/ ("data/demo_0", "data/demo_1", ..., "data/demo_10"), in the order
// of their numbers. Throws eq::Error when there is none. `file` names the file in messages.
std::vector<std::string> hdf5_demos(hid_t file, const std::string& file_name);

// A dataset access property list whose chunk cache holds every chunk one step's slab touches
// (twice over), so that reading or writing a dataset step by step decompresses and compresses
// each chunk once; for a contiguous dataset, the default list.
Hdf5Id hdf5_step_access(hid_t dataset);

// One image dataset of a demo, opened with hdf5_step_access.
struct Hdf5ImageSet {
  Hdf5Id dataset;
  std::vector<hsize_t> dims;
  int rows = 0, cols = 0, channels = 1;

  hsize_t steps() const { return dims.empty() ? 0 : dims[0]; }
};

// Opens `key` below `demo` (the group at `demo_path` of the file `file_name`). With `steps`,
// it must hold that many images. Throws eq::Error naming it for a key that is missing (the
// message lists the demo's image datasets), not a dataset, not T x H x W (x C) 8-bit samples
// with C from 1 to 4, or of another length.
Hdf5ImageSet hdf5_open_images(hid_t demo, const std::string& file_name,
                              const std::string& demo_path, const std::string& key,
                              std::optional<hsize_t> steps = std::nullopt);

// The hyperslab of step `step` of `set`, in the file and in memory (for H5Dread, H5Dwrite).
void hdf5_step_slab(const Hdf5ImageSet& set, hsize_t step, Hdf5Id& file_space,
                    Hdf5Id& memory_space);

// Step `step` of `set` as a new H x W image of `channels` 8-bit channels; false when libhdf5
// cannot read it (a damaged file).
bool hdf5_read_step(const Hdf5ImageSet& set, hsize_t step, cv::Mat& image);

// Every step of one image key in every demo of a list of files, in order (files as given,
// demos by number, steps in order), one image at a time: what eq-fit --dataset hdf5 reads.
class Hdf5ImageSource {
 public:
  // `every` takes steps 0, N, 2N, ... of each demo. Nothing is opened before next().
  Hdf5ImageSource(std::vector<std::string> files, std::string key, int every = 1);

  // The size of the image next() reads next, or false at the end: what a caller checks before
  // the image is allocated (a damaged or hostile file may announce 100000 x 100000 pixels).
  // Throws eq::Error for a bad file, demo or dataset.
  bool upcoming(cv::Size& size);
  // The place of that image ("'x.hdf5' data/demo_0 step 3"), after upcoming() returned true.
  std::string upcoming_label() const;
  // The next image into `image` and its place into `label` ("'x.hdf5' data/demo_0 step 3"), or
  // false at the end. Throws eq::Error for a bad file, demo or dataset.
  bool next(cv::Mat& image, std::string& label);

 private:
  bool open_next_demo();

  std::vector<std::string> m_files;
  std::string m_key;
  hsize_t m_every;
  std::size_t m_file_index = 0;
  Hdf5Id m_access, m_file;
  std::vector<std::string> m_demos;
  std::size_t m_demo_index = 0;
  std::optional<Hdf5ImageSet> m_set;
  hsize_t m_step = 0;
};

}  // namespace eq::dataset
