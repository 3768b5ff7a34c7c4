#include "eq/dataset/hdf5_images.hpp"

#include <algorithm>
#include <utility>

#include "eq/error.hpp"

namespace eq::dataset {
namespace {

bool hdf5_is_image_shape(hid_t dataset, const std::vector<hsize_t>& dims) {
  Hdf5Id type(H5Dget_type(dataset), H5Tclose);
  const bool bytes = H5Tget_class(type.get()) == H5T_INTEGER && H5Tget_size(type.get()) == 1;
  const bool shaped = (dims.size() == 3 || dims.size() == 4) &&
                      (dims.size() == 3 || (dims[3] >= 1 && dims[3] <= 4));
  return bytes && shaped;
}

herr_t hdf5_visit_image_sets(hid_t group, const char* name, const H5O_info_t* info, void* data) {
  if (info->type != H5O_TYPE_DATASET)
    return 0;
  Hdf5Id dataset(H5Dopen2(group, name, H5P_DEFAULT), H5Dclose);
  if (dataset.valid() && hdf5_is_image_shape(dataset.get(), hdf5_dims(dataset.get())))
    static_cast<std::vector<std::string>*>(data)->push_back(name);
  return 0;
}

// "; its image datasets: 'obs/agentview_rgb', 'obs/eye_in_hand_rgb'" for a message.
std::string hdf5_image_sets_text(hid_t demo) {
  std::vector<std::string> names;
  if (H5Ovisit2(demo, H5_INDEX_NAME, H5_ITER_INC, hdf5_visit_image_sets, &names, H5O_INFO_BASIC) <
          0 ||
      names.empty())
    return "; it holds no image dataset (T x H x W x C uint8)";
  std::string text = "; its image datasets: ";
  for (std::size_t i = 0; i < names.size(); ++i)
    text += (i ? ", " : "") + quote(names[i]);
  return text;
}

}  // namespace

Hdf5Id hdf5_stepwise_file_access() {
  Hdf5Id access(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  hdf5_check(access.valid() ? H5Pset_sieve_buf_size(access.get(), 0) : -1, "cannot set up HDF5");
  return access;
}

Hdf5Id hdf5_open_demonstrations(const std::string& path, hid_t access) {
  Hdf5Id file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, access), H5Fclose);
  if (!file.valid())
    throw Error("cannot open " + quote(path) + " as an HDF5 file (cut short or not HDF5)");
  if (!hdf5_has_link(file.get(), "data"))
    throw Error(quote(path) + " has no group 'data' (not a LIBERO or robomimic file)");
  return file;
}

std::vector<std::string> hdf5_demos(hid_t file, const std::string& file_name) {
  Hdf5Id data(H5Gopen2(file, "data", H5P_DEFAULT), H5Gclose);
  H5G_info_t info;
  hdf5_check(data.valid() ? H5Gget_info(data.get(), &info) : -1,
             "cannot read " + quote(file_name) + " data");
  std::vector<std::string> names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const std::string name = hdf5_link_name(data.get(), i);
    if (name.rfind("demo_", 0) == 0)
      names.push_back("data/" + name);
  }
  std::sort(names.begin(), names.end(), [](const std::string& a, const std::string& b) {
    return a.size() != b.size() ? a.size() < b.size() : a < b;
  });
  if (names.empty())
    throw Error(quote(file_name) + " data holds no demo_<i> group");
  return names;
}

// Fully read or written chunks go first (w0 = 1). HDF5's default cache, 1 MB, holds the
// chunks of one 128 x 128 RGB step at most; a chunk evicted half written is compressed,
// written, read back and decompressed at the next step.
Hdf5Id hdf5_step_access(hid_t dataset) {
  Hdf5Id access(H5Pcreate(H5P_DATASET_ACCESS), H5Pclose);
  Hdf5Id create(H5Dget_create_plist(dataset), H5Pclose);
  if (!access.valid() || !create.valid() || H5Pget_layout(create.get()) != H5D_CHUNKED)
    return access;
  const auto dims = hdf5_dims(dataset);
  std::vector<hsize_t> chunk(dims.size(), 1);
  if (dims.empty() || H5Pget_chunk(create.get(), static_cast<int>(chunk.size()), chunk.data()) < 0)
    return access;
  Hdf5Id type(H5Dget_type(dataset), H5Tclose);
  std::size_t chunks = 1;
  std::size_t chunk_bytes = H5Tget_size(type.get());
  for (std::size_t d = 0; d < dims.size(); ++d) {
    chunk_bytes *= static_cast<std::size_t>(std::max<hsize_t>(chunk[d], 1));
    if (d > 0)
      chunks *= static_cast<std::size_t>((dims[d] + chunk[d] - 1) / std::max<hsize_t>(chunk[d], 1));
  }
  // Twice the chunks of a step (the next step's row may start before the last one's is
  // evicted), and about 100 hash slots per chunk, as HDF5's guide advises.
  const std::size_t bytes = std::max<std::size_t>(2 * chunks * chunk_bytes, 1 << 20);
  H5Pset_chunk_cache(access.get(), 100 * 2 * chunks + 1, bytes, 1.0);
  return access;
}

Hdf5ImageSet hdf5_open_images(hid_t demo, const std::string& file_name,
                              const std::string& demo_path, const std::string& key,
                              std::optional<hsize_t> steps) {
  const std::string where = quote(file_name) + " " + demo_path;
  if (!hdf5_has_link(demo, key))
    throw Error(where + " has no dataset " + quote(key) + hdf5_image_sets_text(demo));
  Hdf5ImageSet set;
  {
    Hdf5Id probe(H5Dopen2(demo, key.c_str(), H5P_DEFAULT), H5Dclose);
    if (!probe.valid())
      throw Error(where + "/" + key + " is not a dataset");
    const Hdf5Id access = hdf5_step_access(probe.get());
    probe.reset();  // a dataset opened again while open keeps its first chunk cache
    set.dataset = Hdf5Id(H5Dopen2(demo, key.c_str(), access.get()), H5Dclose);
  }
  if (!set.dataset.valid())
    throw Error(where + "/" + key + " is not a dataset");
  set.dims = hdf5_dims(set.dataset.get());
  if (!hdf5_is_image_shape(set.dataset.get(), set.dims)) {
    Hdf5Id type(H5Dget_type(set.dataset.get()), H5Tclose);
    const bool bytes = H5Tget_class(type.get()) == H5T_INTEGER && H5Tget_size(type.get()) == 1;
    throw Error(where + "/" + key + " is " + hdf5_shape_text(set.dims) +
                (bytes ? "" : " of other than 8-bit samples") +
                ": expected T x H x W x C uint8 images (C from 1 to 4)");
  }
  if (steps && set.dims[0] != *steps) {
    throw Error(where + "/" + key + " has " + std::to_string(set.dims[0]) +
                " images, not one per step (" + std::to_string(*steps) + ")");
  }
  set.rows = static_cast<int>(set.dims[1]);
  set.cols = static_cast<int>(set.dims[2]);
  set.channels = set.dims.size() == 4 ? static_cast<int>(set.dims[3]) : 1;
  return set;
}

void hdf5_step_slab(const Hdf5ImageSet& set, hsize_t step, Hdf5Id& file_space,
                    Hdf5Id& memory_space) {
  std::vector<hsize_t> start(set.dims.size(), 0), count = set.dims;
  start[0] = step;
  count[0] = 1;
  file_space = Hdf5Id(H5Dget_space(set.dataset.get()), H5Sclose);
  H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(),
                      nullptr);
  memory_space =
      Hdf5Id(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr), H5Sclose);
}

bool hdf5_read_step(const Hdf5ImageSet& set, hsize_t step, cv::Mat& image) {
  image = cv::Mat(set.rows, set.cols, CV_8UC(set.channels));
  Hdf5Id file_space, memory_space;
  hdf5_step_slab(set, step, file_space, memory_space);
  return H5Dread(set.dataset.get(), H5T_NATIVE_UCHAR, memory_space.get(), file_space.get(),
                 H5P_DEFAULT, image.data) >= 0;
}

Hdf5ImageSource::Hdf5ImageSource(std::vector<std::string> files, std::string key, int every)
    : m_files(std::move(files)),
      m_key(std::move(key)),
      m_every(static_cast<hsize_t>(std::max(every, 1))) {}

bool Hdf5ImageSource::open_next_demo() {
  m_set.reset();
  while (m_demo_index >= m_demos.size()) {
    m_file.reset();
    m_demos.clear();
    m_demo_index = 0;
    if (m_file_index >= m_files.size())
      return false;
    if (!m_access.valid())
      m_access = hdf5_stepwise_file_access();
    const std::string& path = m_files[m_file_index++];
    m_file = hdf5_open_demonstrations(path, m_access.get());
    m_demos = hdf5_demos(m_file.get(), path);
  }
  const std::string& path = m_files[m_file_index - 1];
  const std::string& demo_path = m_demos[m_demo_index++];
  Hdf5Id demo(H5Gopen2(m_file.get(), demo_path.c_str(), H5P_DEFAULT), H5Gclose);
  if (!demo.valid())
    throw Error("cannot open " + quote(path) + " " + demo_path + " (a damaged file?)");
  m_set = hdf5_open_images(demo.get(), path, demo_path, m_key);
  m_step = 0;
  return true;
}

bool Hdf5ImageSource::upcoming(cv::Size& size) {
  while (!m_set || m_step >= m_set->steps()) {
    if (!open_next_demo())
      return false;
  }
  size = cv::Size(m_set->cols, m_set->rows);
  return true;
}

std::string Hdf5ImageSource::upcoming_label() const {
  return quote(m_files[m_file_index - 1]) + " " + m_demos[m_demo_index - 1] + " step " +
         std::to_string(m_step);
}

bool Hdf5ImageSource::next(cv::Mat& image, std::string& label) {
  cv::Size size;
  if (!upcoming(size))
    return false;
  label = upcoming_label();
  if (!hdf5_read_step(*m_set, m_step, image))
    throw Error("cannot read " + label + " " + quote(m_key) + " (a damaged file?)");
  m_step += m_every;
  return true;
}

}  // namespace eq::dataset
