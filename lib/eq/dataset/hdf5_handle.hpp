#pragma once
// A thin C++ layer over libhdf5's C API for the dataset readers and writers (hdf5.cpp,
// hdf5_images.cpp): identifiers closed by their own close function, and the queries they share.
// Include only from translation units that link libhdf5 (CMakeLists.txt: eq-dataset and the
// dataset plug-in).

#include <hdf5.h>

#include <string>
#include <vector>

namespace eq::dataset {

// An HDF5 identifier closed by its own close function (H5Dclose, H5Gclose, ...); -1 is none.
class Hdf5Id {
 public:
  Hdf5Id() = default;
  Hdf5Id(hid_t id, herr_t (*close)(hid_t)) : m_id(id), m_close(close) {}
  ~Hdf5Id() { reset(); }
  Hdf5Id(Hdf5Id&& other) noexcept : m_id(other.m_id), m_close(other.m_close) { other.m_id = -1; }
  Hdf5Id& operator=(Hdf5Id&& other) noexcept {
    if (this != &other) {
      reset();
      m_id = other.m_id;
      m_close = other.m_close;
      other.m_id = -1;
    }
    return *this;
  }
  Hdf5Id(const Hdf5Id&) = delete;
  Hdf5Id& operator=(const Hdf5Id&) = delete;
  hid_t get() const { return m_id; }
  bool valid() const { return m_id >= 0; }
  void reset() {
    if (m_id >= 0 && m_close)
      m_close(m_id);
    m_id = -1;
  }

 private:
  hid_t m_id = -1;
  herr_t (*m_close)(hid_t) = nullptr;
};

// Throws eq::Error(what) when `status` is negative (an HDF5 call failed).
void hdf5_check(herr_t status, const std::string& what);

// Whether `path` ("obs/agentview_rgb") exists below `location`, every component checked in
// turn (H5Lexists' rule).
bool hdf5_has_link(hid_t location, const std::string& path);

// The dimensions of a dataset (empty for a scalar).
std::vector<hsize_t> hdf5_dims(hid_t dataset);

// The name of link `index` of `group`, in name order.
std::string hdf5_link_name(hid_t group, hsize_t index);

// "4 x 24 x 24 x 3", or "a scalar".
std::string hdf5_shape_text(const std::vector<hsize_t>& dims);

}  // namespace eq::dataset
