#include "eq/dataset/hdf5_handle.hpp"

#include <algorithm>

#include "eq/error.hpp"

namespace eq::dataset {

void hdf5_check(herr_t status, const std::string& what) {
  if (status < 0)
    throw Error(what);
}

bool hdf5_has_link(hid_t location, const std::string& path) {
  // Each component must exist before the next is asked for (H5Lexists' rule).
  std::size_t slash = 0;
  while ((slash = path.find('/', slash + 1)) != std::string::npos) {
    if (H5Lexists(location, path.substr(0, slash).c_str(), H5P_DEFAULT) <= 0)
      return false;
  }
  return H5Lexists(location, path.c_str(), H5P_DEFAULT) > 0;
}

std::vector<hsize_t> hdf5_dims(hid_t dataset) {
  Hdf5Id space(H5Dget_space(dataset), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 0)));
  if (rank > 0)
    H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  return dims;
}

std::string hdf5_link_name(hid_t group, hsize_t index) {
  const ssize_t length =
      H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, index, nullptr, 0, H5P_DEFAULT);
  std::string name(static_cast<std::size_t>(std::max<ssize_t>(length, 0)), '\0');
  H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, index, name.data(), name.size() + 1,
                     H5P_DEFAULT);
  return name;
}

std::string hdf5_shape_text(const std::vector<hsize_t>& dims) {
  std::string text;
  for (std::size_t i = 0; i < dims.size(); ++i)
    text += (i ? " x " : "") + std::to_string(dims[i]);
  return text.empty() ? "a scalar" : text;
}

}  // namespace eq::dataset
