#include "eq/dataset/hdf5.hpp"

#include <hdf5.h>

#include <algorithm>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "eq/batch/ordered_pool.hpp"
#include "eq/dataset/file_run.hpp"
#include "eq/dataset/step_canonicalizer.hpp"
#include "eq/error.hpp"
#include "eq/io/atomic_file.hpp"

namespace eq::dataset {
namespace {

// An HDF5 identifier closed by its own close function.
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

// The name of link `index` of `group`, in name order.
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

// Copies the attributes of one object to another (the root group, which H5Ocopy cannot copy).
void hdf5_copy_attributes(hid_t from, hid_t to, const std::string& where) {
  H5O_info_t info;
  hdf5_check(H5Oget_info2(from, &info, H5O_INFO_NUM_ATTRS), "cannot read " + where);
  for (hsize_t i = 0; i < info.num_attrs; ++i) {
    Hdf5Id attribute(
        H5Aopen_by_idx(from, ".", H5_INDEX_CRT_ORDER, H5_ITER_INC, i, H5P_DEFAULT, H5P_DEFAULT),
        H5Aclose);
    if (!attribute.valid()) {  // files without creation order: by name
      attribute =
          Hdf5Id(H5Aopen_by_idx(from, ".", H5_INDEX_NAME, H5_ITER_INC, i, H5P_DEFAULT, H5P_DEFAULT),
                 H5Aclose);
    }
    if (!attribute.valid())
      throw Error("cannot read attribute " + std::to_string(i) + " of " + where);
    const ssize_t length = H5Aget_name(attribute.get(), 0, nullptr);
    std::string name(static_cast<std::size_t>(std::max<ssize_t>(length, 0)), '\0');
    H5Aget_name(attribute.get(), name.size() + 1, name.data());
    Hdf5Id type(H5Aget_type(attribute.get()), H5Tclose);
    Hdf5Id space(H5Aget_space(attribute.get()), H5Sclose);
    const hssize_t count = H5Sget_simple_extent_npoints(space.get());
    std::vector<unsigned char> bytes(static_cast<std::size_t>(count) * H5Tget_size(type.get()) + 1);
    hdf5_check(H5Aread(attribute.get(), type.get(), bytes.data()),
               "cannot read attribute " + quote(name) + " of " + where);
    Hdf5Id copy(H5Acreate2(to, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                H5Aclose);
    if (!copy.valid() || H5Awrite(copy.get(), type.get(), bytes.data()) < 0)
      throw Error("cannot copy attribute " + quote(name) + " of " + where);
    if (H5Tdetect_class(type.get(), H5T_VLEN) > 0 ||
        (H5Tget_class(type.get()) == H5T_STRING && H5Tis_variable_str(type.get()) > 0))
      H5Dvlen_reclaim(type.get(), space.get(), H5P_DEFAULT, bytes.data());
  }
}

// A float dataset of a demo with one row per step, read whole as doubles.
struct Hdf5FloatSet {
  std::string path;                // below the demo: "obs/ee_pos"
  std::vector<std::string> parts;  // {"obs", "ee_pos"}
  std::size_t per_step = 0;
  std::vector<double> values;  // T x per_step
  bool changed = false;
};

struct Hdf5VisitState {
  hid_t demo = -1;
  hsize_t steps = 0;
  std::vector<std::string> skip;
  std::vector<Hdf5FloatSet> sets;
};

herr_t hdf5_visit_float_sets(hid_t, const char* name, const H5O_info_t* info, void* data) {
  auto& state = *static_cast<Hdf5VisitState*>(data);
  if (info->type != H5O_TYPE_DATASET || std::string(name) == "eq_transforms" ||
      std::find(state.skip.begin(), state.skip.end(), name) != state.skip.end())
    return 0;
  Hdf5Id dataset(H5Dopen2(state.demo, name, H5P_DEFAULT), H5Dclose);
  if (!dataset.valid())
    return 0;
  Hdf5Id type(H5Dget_type(dataset.get()), H5Tclose);
  const auto dims = hdf5_dims(dataset.get());
  if (H5Tget_class(type.get()) != H5T_FLOAT || dims.empty() || dims.size() > 2 ||
      dims[0] != state.steps)
    return 0;
  Hdf5FloatSet set;
  set.path = name;
  std::size_t begin = 0;
  for (;;) {
    const std::size_t slash = set.path.find('/', begin);
    set.parts.push_back(set.path.substr(begin, slash - begin));
    if (slash == std::string::npos)
      break;
    begin = slash + 1;
  }
  set.per_step = dims.size() == 2 ? static_cast<std::size_t>(dims[1]) : 1;
  set.values.resize(static_cast<std::size_t>(state.steps) * set.per_step);
  if (!set.values.empty() && H5Dread(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL,
                                     H5P_DEFAULT, set.values.data()) < 0)
    return -1;
  state.sets.push_back(std::move(set));
  return 0;
}

// One image dataset of a demo: T x H x W (x C) uint8.
struct Hdf5ImageSet {
  Hdf5Id dataset;
  std::vector<hsize_t> dims;
  int rows = 0, cols = 0, channels = 1;
};

struct Hdf5StepTask {
  int step = 0;
  std::vector<cv::Mat> images;
  action::Json document;
};

struct Hdf5StepResult {
  int step = 0;
  std::vector<cv::Mat> images;
  action::Json document;
  std::string record;
};

class Hdf5File {
 public:
  Hdf5File(const DatasetOptions& options, const StepCanonicalizer& canonicalizer, int threads)
      : m_options(options), m_canonicalizer(canonicalizer), m_threads(threads) {}

  void run(const std::string& input, const std::string& output, const std::string& records,
           batch::Progress& progress) {
    m_input = input;
    const bool replace = m_options.overwrite || m_options.resume;
    io::AtomicFile out_file(output, replace, m_options.fsync);
    io::AtomicFile record_file(records, replace, m_options.fsync);
    {
      Hdf5Id in(H5Fopen(input.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
      if (!in.valid())
        throw Error("cannot open " + quote(input) + " as an HDF5 file (cut short or not HDF5)");
      if (!hdf5_has_link(in.get(), "data"))
        throw Error(quote(input) + " has no group 'data' (not a LIBERO or robomimic file)");
      Hdf5Id out(
          H5Fcreate(out_file.temporary_path().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT),
          H5Fclose);
      if (!out.valid())
        throw Error("cannot create the HDF5 file for " + quote(output));
      copy_all(in.get(), out.get());
      for (const auto& demo : demos(in.get()))
        this->demo(out.get(), demo, record_file, progress);
      hdf5_check(H5Fflush(out.get(), H5F_SCOPE_GLOBAL), "cannot write " + quote(output));
    }
    out_file.commit();
    record_file.commit();
  }

 private:
  std::string where(const std::string& path) const { return quote(m_input) + " " + path; }

  void copy_all(hid_t in, hid_t out) const {
    Hdf5Id root_in(H5Gopen2(in, "/", H5P_DEFAULT), H5Gclose);
    Hdf5Id root_out(H5Gopen2(out, "/", H5P_DEFAULT), H5Gclose);
    hdf5_copy_attributes(root_in.get(), root_out.get(), where("/"));
    H5G_info_t info;
    hdf5_check(H5Gget_info(root_in.get(), &info), "cannot read " + where("/"));
    for (hsize_t i = 0; i < info.nlinks; ++i) {
      const std::string name = hdf5_link_name(root_in.get(), i);
      hdf5_check(H5Ocopy(root_in.get(), name.c_str(), root_out.get(), name.c_str(), H5P_DEFAULT,
                         H5P_DEFAULT),
                 "cannot copy " + where(name) + " (a damaged file?)");
    }
  }

  // The demos of data/ that hold the first image dataset, in the order of their numbers.
  std::vector<std::string> demos(hid_t in) const {
    Hdf5Id data(H5Gopen2(in, "data", H5P_DEFAULT), H5Gclose);
    H5G_info_t info;
    hdf5_check(H5Gget_info(data.get(), &info), "cannot read " + where("data"));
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
      throw Error(where("data") + " holds no demo_<i> group");
    return names;
  }

  Hdf5ImageSet open_images(hid_t demo, const std::string& demo_path, const std::string& key,
                           std::optional<hsize_t> steps) const {
    if (!hdf5_has_link(demo, key))
      throw Error(where(demo_path) + " has no dataset " + quote(key));
    Hdf5ImageSet set;
    set.dataset = Hdf5Id(H5Dopen2(demo, key.c_str(), H5P_DEFAULT), H5Dclose);
    if (!set.dataset.valid())
      throw Error(where(demo_path + "/" + key) + " is not a dataset");
    set.dims = hdf5_dims(set.dataset.get());
    Hdf5Id type(H5Dget_type(set.dataset.get()), H5Tclose);
    const bool bytes = H5Tget_class(type.get()) == H5T_INTEGER && H5Tget_size(type.get()) == 1;
    const bool shaped = (set.dims.size() == 3 || set.dims.size() == 4) &&
                        (set.dims.size() == 3 || (set.dims[3] >= 1 && set.dims[3] <= 4));
    if (!bytes || !shaped) {
      throw Error(where(demo_path + "/" + key) + " is " + hdf5_shape_text(set.dims) +
                  (bytes ? "" : " of other than 8-bit samples") +
                  ": expected T x H x W x C uint8 images (C from 1 to 4)");
    }
    if (steps && set.dims[0] != *steps) {
      throw Error(where(demo_path + "/" + key) + " has " + std::to_string(set.dims[0]) +
                  " images, not one per step (" + std::to_string(*steps) + ")");
    }
    set.rows = static_cast<int>(set.dims[1]);
    set.cols = static_cast<int>(set.dims[2]);
    set.channels = set.dims.size() == 4 ? static_cast<int>(set.dims[3]) : 1;
    return set;
  }

  // The hyperslab of step `step` of an image set, in the file and in memory.
  static void step_slab(const Hdf5ImageSet& set, int step, Hdf5Id& file_space,
                        Hdf5Id& memory_space) {
    std::vector<hsize_t> start(set.dims.size(), 0), count = set.dims;
    start[0] = static_cast<hsize_t>(step);
    count[0] = 1;
    file_space = Hdf5Id(H5Dget_space(set.dataset.get()), H5Sclose);
    H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(),
                        nullptr);
    memory_space =
        Hdf5Id(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr), H5Sclose);
  }

  void demo(hid_t out, const std::string& path, io::AtomicFile& record_file,
            batch::Progress& progress) const {
    Hdf5Id group(H5Gopen2(out, path.c_str(), H5P_DEFAULT), H5Gclose);
    std::vector<Hdf5ImageSet> images;
    for (const auto& key : m_options.images) {
      images.push_back(
          open_images(group.get(), path, key,
                      images.empty() ? std::nullopt : std::optional<hsize_t>(images[0].dims[0])));
      const auto& set = images.back();
      if (set.rows != set.cols) {
        throw Error(where(path + "/" + key) + " holds " + std::to_string(set.cols) + "x" +
                    std::to_string(set.rows) +
                    " images: the file keeps its shapes, so they must be square");
      }
    }
    const hsize_t steps = images[0].dims[0];
    Hdf5VisitState floats;
    floats.demo = group.get();
    floats.steps = steps;
    floats.skip = m_options.images;
    if (m_canonicalizer.has_schema()) {
      hdf5_check(H5Ovisit2(group.get(), H5_INDEX_NAME, H5_ITER_INC, hdf5_visit_float_sets, &floats,
                           H5O_INFO_BASIC),
                 "cannot read the float datasets of " + where(path));
    }
    std::mutex hdf5_lock;  // the HDF5 library is not thread-safe: next() and emit() share it
    std::vector<std::string> lines(static_cast<std::size_t>(steps));
    int next_step = 0;
    const std::function<std::optional<Hdf5StepTask>()> next = [&]() -> std::optional<Hdf5StepTask> {
      if (static_cast<hsize_t>(next_step) >= steps)
        return std::nullopt;
      Hdf5StepTask task;
      task.step = next_step++;
      std::lock_guard lock(hdf5_lock);
      for (std::size_t i = 0; i < images.size(); ++i) {
        const auto& set = images[i];
        cv::Mat image(set.rows, set.cols, CV_8UC(set.channels));
        Hdf5Id file_space, memory_space;
        step_slab(set, task.step, file_space, memory_space);
        if (H5Dread(set.dataset.get(), H5T_NATIVE_UCHAR, memory_space.get(), file_space.get(),
                    H5P_DEFAULT, image.data) < 0) {
          throw Error("cannot read " + where(path) + " step " + std::to_string(task.step) + " " +
                      quote(m_options.images[i]) + " (a damaged file?)");
        }
        task.images.push_back(image);
      }
      if (!floats.sets.empty()) {
        task.document = action::Json::object();
        for (const auto& set : floats.sets) {
          action::Json* node = &task.document;
          for (const auto& part : set.parts)
            node = &(*node)[part];
          *node = action::Json::array();
          for (std::size_t k = 0; k < set.per_step; ++k)
            node->push_back(set.values[static_cast<std::size_t>(task.step) * set.per_step + k]);
        }
      }
      return task;
    };
    const std::function<Hdf5StepResult(Hdf5StepTask&, int)> work = [&](Hdf5StepTask& task,
                                                                       int worker) {
      const std::string at = where(path) + " step " + std::to_string(task.step);
      Hdf5StepResult result;
      result.step = task.step;
      result.images = std::move(task.images);
      const TransformRecord record =
          m_canonicalizer.canonicalize(result.images, m_options.images, worker, at);
      if (!floats.sets.empty())
        result.document = m_canonicalizer.map_step(task.document, record, at);
      result.record = to_json(record).dump();
      return result;
    };
    const std::function<void(Hdf5StepResult&)> emit = [&](Hdf5StepResult& result) {
      const std::string at = where(path) + " step " + std::to_string(result.step);
      {
        std::lock_guard lock(hdf5_lock);
        for (std::size_t i = 0; i < images.size(); ++i) {
          const cv::Mat& image = result.images[i];
          const auto& set = images[i];
          if (image.rows != set.rows || image.cols != set.cols || !image.isContinuous())
            throw Error(at + ": the canonical image is not the dataset's size");
          Hdf5Id file_space, memory_space;
          step_slab(set, result.step, file_space, memory_space);
          hdf5_check(H5Dwrite(set.dataset.get(), H5T_NATIVE_UCHAR, memory_space.get(),
                              file_space.get(), H5P_DEFAULT, image.data),
                     "cannot write " + at);
        }
      }
      for (auto& set : floats.sets) {
        const action::Json* node = &result.document;
        for (const auto& part : set.parts)
          node = node->is_object() && node->contains(part) ? &(*node)[part] : nullptr;
        if (!node || !node->is_array() || node->size() != set.per_step)
          throw Error(at + " " + quote(set.path) + ": the schema changed its shape");
        for (std::size_t k = 0; k < set.per_step; ++k) {
          double& value = set.values[static_cast<std::size_t>(result.step) * set.per_step + k];
          const double mapped = (*node)[k].get<double>();
          if (mapped != value) {
            value = mapped;
            set.changed = true;
          }
        }
      }
      nlohmann::json line = nlohmann::json::parse(result.record);
      lines[static_cast<std::size_t>(result.step)] = result.record;
      line["demo"] = path.substr(5);
      line["step"] = result.step;
      record_file.write(line.dump() + "\n");
      progress.advance();
    };
    batch::run_in_order<Hdf5StepTask, Hdf5StepResult>(
        m_threads, 2 * static_cast<std::size_t>(m_threads), next, work, emit);

    for (const auto& set : floats.sets) {
      if (!set.changed)
        continue;
      Hdf5Id dataset(H5Dopen2(group.get(), set.path.c_str(), H5P_DEFAULT), H5Dclose);
      hdf5_check(H5Dwrite(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT,
                          set.values.data()),
                 "cannot write " + where(path + "/" + set.path));
    }
    write_records(group.get(), path, lines);
  }

  // The demo's eq_transforms: one variable-length UTF-8 string per step.
  void write_records(hid_t group, const std::string& path,
                     const std::vector<std::string>& lines) const {
    if (hdf5_has_link(group, "eq_transforms"))
      throw Error(where(path) + " already has eq_transforms (a canonical file as input?)");
    Hdf5Id type(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(type.get(), H5T_VARIABLE);
    H5Tset_cset(type.get(), H5T_CSET_UTF8);
    const hsize_t count = lines.size();
    Hdf5Id space(H5Screate_simple(1, &count, nullptr), H5Sclose);
    Hdf5Id dataset(H5Dcreate2(group, "eq_transforms", type.get(), space.get(), H5P_DEFAULT,
                              H5P_DEFAULT, H5P_DEFAULT),
                   H5Dclose);
    std::vector<const char*> pointers;
    for (const auto& line : lines)
      pointers.push_back(line.c_str());
    if (!dataset.valid() || (count > 0 && H5Dwrite(dataset.get(), type.get(), H5S_ALL, H5S_ALL,
                                                   H5P_DEFAULT, pointers.data()) < 0))
      throw Error("cannot write " + where(path + "/eq_transforms"));
  }

  const DatasetOptions& m_options;
  const StepCanonicalizer& m_canonicalizer;
  int m_threads;
  std::string m_input;
};

}  // namespace

int run_hdf5(const DatasetOptions& options) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors are ours to report, in one line
  const FormatRun format{"hdf5",
                         "each demo's listed image datasets, canonical, and the float datasets "
                         "the action schema names, in the canonical frame; eq_transforms added "
                         "to each demo; nothing else",
                         {}};
  return run_format(options, format, [&](const StepCanonicalizer& canonicalizer, int threads) {
    auto file = std::make_shared<Hdf5File>(options, canonicalizer, threads);
    return FileWork(
        [file](const std::string& input, const std::string& output, const std::string& records,
               batch::Progress& progress) { file->run(input, output, records, progress); });
  });
}

}  // namespace eq::dataset
