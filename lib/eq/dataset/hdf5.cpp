#include "eq/dataset/hdf5.hpp"

#include <algorithm>
#include <cstring>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "eq/batch/ordered_pool.hpp"
#include "eq/canvas.hpp"
#include "eq/dataset/file_run.hpp"
#include "eq/dataset/hdf5_images.hpp"
#include "eq/dataset/step_canonicalizer.hpp"
#include "eq/error.hpp"
#include "eq/io/atomic_file.hpp"

namespace eq::dataset {
namespace {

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

// Every string of a JSON document that starts with '/' (the pointers of an action schema:
// field paths and any other member it reads).
void hdf5_collect_pointers(const action::Json& json, std::vector<std::string>& out) {
  if (json.is_string()) {
    const auto& text = json.get_ref<const std::string&>();
    if (!text.empty() && text[0] == '/')
      out.push_back(text);
  } else if (json.is_structured()) {
    for (const auto& item : json)
      hdf5_collect_pointers(item, out);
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
  std::vector<std::string> pointers;  // the schema's: only datasets on their paths are read
  std::vector<Hdf5FloatSet> sets;
};

// Whether the dataset at `path` below the demo ("obs/ee_pos") lies on one of `pointers`
// ("/obs/ee_pos", "/obs", "/obs/ee_pos/0"), so that the schema can read it. Names with '~'
// (escaped in pointers) are always read.
bool hdf5_on_pointers(const std::string& path, const std::vector<std::string>& pointers) {
  if (path.find('~') != std::string::npos)
    return true;
  const std::string own = "/" + path;
  for (const auto& p : pointers) {
    const std::size_t n = std::min(own.size(), p.size());
    if (own.compare(0, n, p, 0, n) == 0 &&
        (own.size() == p.size() || (own.size() < p.size() ? p[n] == '/' : own[n] == '/')))
      return true;
  }
  return false;
}

herr_t hdf5_visit_float_sets(hid_t, const char* name, const H5O_info_t* info, void* data) {
  auto& state = *static_cast<Hdf5VisitState*>(data);
  if (info->type != H5O_TYPE_DATASET || std::string(name) == "eq_transforms" ||
      std::find(state.skip.begin(), state.skip.end(), name) != state.skip.end() ||
      !hdf5_on_pointers(name, state.pointers))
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

// `json` (one JSON object as nlohmann's dump() writes it: no spaces) without its top-level
// members whose text starts with one of `keys` ("\"step\":"). Strings, arrays and objects
// inside it are skipped whole, so a nested member of the same name stays.
std::string hdf5_without_members(const std::string& json, std::initializer_list<const char*> keys) {
  std::string out;
  out.reserve(json.size());
  std::size_t i = 0;
  int depth = 0;
  bool in_string = false;
  std::size_t member = std::string::npos;  // where the current top-level member begins
  auto drop = [&](std::size_t begin) {
    for (const char* key : keys) {
      if (json.compare(begin, std::strlen(key), key) == 0)
        return true;
    }
    return false;
  };
  for (; i < json.size(); ++i) {
    const char c = json[i];
    if (in_string) {
      if (c == '\\')
        ++i;
      else if (c == '"')
        in_string = false;
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '{' || c == '[') {
      if (++depth == 1)
        member = i + 1;
    } else if (c == '}' || c == ']' || (c == ',' && depth == 1)) {
      if (depth == 1) {
        // The member json[member, i) ends here (at ',' or the closing brace).
        if (member < i && !drop(member))
          out.append(out.empty() ? "{" : ",").append(json, member, i - member);
        member = i + 1;
      }
      if (c != ',')
        --depth;
    }
  }
  return out.empty() ? "{}" : out + "}";
}

struct Hdf5StepTask {
  int step = 0;
  std::vector<cv::Mat> images;
  action::Json document;
};

struct Hdf5StepResult {
  int step = 0;
  std::vector<cv::Mat> images;
  action::Json document;
  std::string record;  // the transform record, for eq_transforms
  std::string line;    // the same with "demo" and "step", for NAME.eq.jsonl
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
      const Hdf5Id access = hdf5_stepwise_file_access();
      const Hdf5Id in = hdf5_open_demonstrations(input, access.get());
      Hdf5Id out(
          H5Fcreate(out_file.temporary_path().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, access.get()),
          H5Fclose);
      if (!out.valid())
        throw Error("cannot create the HDF5 file for " + quote(output));
      copy_all(in.get(), out.get());
      for (const auto& demo : hdf5_demos(in.get(), m_input))
        this->demo(in.get(), out.get(), demo, record_file, progress);
      hdf5_check(H5Fflush(out.get(), H5F_SCOPE_GLOBAL), "cannot write " + quote(output));
    }
    commit_outputs(
        m_options, output, [&] { out_file.commit(); }, record_file);
  }

 private:
  std::string where(const std::string& path) const { return quote(m_input) + " " + path; }

  // Copies `in` into `out` object by object (H5Ocopy), except the --image datasets of the
  // demos, which are created with the same type, shape, creation properties (chunking,
  // compression, fill value) and attributes but not copied: every step of them is written
  // afterwards, so copying their values would move every image twice more.
  void copy_all(hid_t in, hid_t out) const {
    Hdf5Id root_in(H5Gopen2(in, "/", H5P_DEFAULT), H5Gclose);
    Hdf5Id root_out(H5Gopen2(out, "/", H5P_DEFAULT), H5Gclose);
    hdf5_copy_attributes(root_in.get(), root_out.get(), where("/"));
    copy_members(root_in.get(), root_out.get(), "");
  }

  // Whether `path` (from the root) is "data/demo_<i>" or below it on the way to an image key.
  enum class Hdf5CopyKind { copy, descend, create_empty };
  Hdf5CopyKind copy_kind(const std::string& path) const {
    if (path == "data")
      return Hdf5CopyKind::descend;
    if (path.rfind("data/demo_", 0) != 0)
      return Hdf5CopyKind::copy;
    const std::size_t slash = path.find('/', 5);
    if (slash == std::string::npos)
      return Hdf5CopyKind::descend;
    const std::string below = path.substr(slash + 1);
    for (const auto& key : m_options.images) {
      if (key == below)
        return Hdf5CopyKind::create_empty;
      if (key.size() > below.size() && key.compare(0, below.size(), below) == 0 &&
          key[below.size()] == '/')
        return Hdf5CopyKind::descend;
    }
    return Hdf5CopyKind::copy;
  }

  void copy_members(hid_t in, hid_t out, const std::string& prefix) const {
    H5G_info_t info;
    const std::string here = prefix.empty() ? "/" : prefix;
    hdf5_check(H5Gget_info(in, &info), "cannot read " + where(here));
    for (hsize_t i = 0; i < info.nlinks; ++i) {
      const std::string name = hdf5_link_name(in, i);
      const std::string path = prefix.empty() ? name : prefix + "/" + name;
      H5O_info_t object;
      Hdf5CopyKind kind = copy_kind(path);
      if (kind != Hdf5CopyKind::copy) {
        H5L_info_t link;
        const bool hard =
            H5Lget_info(in, name.c_str(), &link, H5P_DEFAULT) >= 0 && link.type == H5L_TYPE_HARD;
        const bool ok = hard && H5Oget_info_by_name2(in, name.c_str(), &object, H5O_INFO_BASIC,
                                                     H5P_DEFAULT) >= 0;
        const H5O_type_t wanted = kind == Hdf5CopyKind::descend ? H5O_TYPE_GROUP : H5O_TYPE_DATASET;
        if (!ok || object.type != wanted)
          kind = Hdf5CopyKind::copy;  // as it is; the demo pass reports what is wrong
      }
      if (kind == Hdf5CopyKind::copy) {
        hdf5_check(H5Ocopy(in, name.c_str(), out, name.c_str(), H5P_DEFAULT, H5P_DEFAULT),
                   "cannot copy " + where(path) + " (a damaged file?)");
      } else if (kind == Hdf5CopyKind::descend) {
        Hdf5Id from(H5Gopen2(in, name.c_str(), H5P_DEFAULT), H5Gclose);
        Hdf5Id properties(from.valid() ? H5Gget_create_plist(from.get()) : -1, H5Pclose);
        if (properties.valid())
          H5Pset_obj_track_times(properties.get(), false);  // the same bytes at every run
        Hdf5Id to(properties.valid()
                      ? H5Gcreate2(out, name.c_str(), H5P_DEFAULT, properties.get(), H5P_DEFAULT)
                      : -1,
                  H5Gclose);
        if (!to.valid())
          throw Error("cannot copy " + where(path) + " (a damaged file?)");
        hdf5_copy_attributes(from.get(), to.get(), where(path));
        copy_members(from.get(), to.get(), path);
      } else {
        Hdf5Id from(H5Dopen2(in, name.c_str(), H5P_DEFAULT), H5Dclose);
        Hdf5Id type(from.valid() ? H5Dget_type(from.get()) : -1, H5Tclose);
        Hdf5Id space(from.valid() ? H5Dget_space(from.get()) : -1, H5Sclose);
        Hdf5Id properties(from.valid() ? H5Dget_create_plist(from.get()) : -1, H5Pclose);
        if (properties.valid())
          H5Pset_obj_track_times(properties.get(), false);  // the same bytes at every run
        Hdf5Id to(type.valid() && space.valid() && properties.valid()
                      ? H5Dcreate2(out, name.c_str(), type.get(), space.get(), H5P_DEFAULT,
                                   properties.get(), H5P_DEFAULT)
                      : -1,
                  H5Dclose);
        if (!to.valid())
          throw Error("cannot copy " + where(path) + " (a damaged file?)");
        hdf5_copy_attributes(from.get(), to.get(), where(path));
      }
    }
  }

  void demo(hid_t in, hid_t out, const std::string& path, io::AtomicFile& record_file,
            batch::Progress& progress) const {
    Hdf5Id input(H5Gopen2(in, path.c_str(), H5P_DEFAULT), H5Gclose);
    Hdf5Id group(H5Gopen2(out, path.c_str(), H5P_DEFAULT), H5Gclose);
    if (!input.valid() || !group.valid())
      throw Error("cannot open " + where(path) + " (a damaged file?)");
    std::vector<Hdf5ImageSet> images;
    std::vector<Hdf5Id> outputs;  // the output's dataset of each image set
    for (const auto& key : m_options.images) {
      images.push_back(hdf5_open_images(
          input.get(), m_input, path, key,
          images.empty() ? std::nullopt : std::optional<hsize_t>(images[0].dims[0])));
      auto& set = images.back();
      const Hdf5Id access = hdf5_step_access(set.dataset.get());
      outputs.emplace_back(H5Dopen2(group.get(), key.c_str(), access.get()), H5Dclose);
      if (!outputs.back().valid())
        throw Error("cannot open the output's " + where(path + "/" + key));
      // The canonical images must have the dataset's shape: the canvas must be the image.
      const OrbitSpec spec = m_options.orbit.spec();
      const cv::Size canvas = make_canvas(cv::Size(set.cols, set.rows), spec.canvas).size;
      if (canvas != cv::Size(set.cols, set.rows)) {
        throw Error(where(path + "/" + key) + " holds " + std::to_string(set.cols) + "x" +
                    std::to_string(set.rows) + " images, which the " +
                    quote(to_string(spec.canvas)) + " canvas makes " +
                    std::to_string(canvas.width) + "x" + std::to_string(canvas.height) +
                    ": the file keeps its shapes (square images, or --canvas keep)");
      }
    }
    const hsize_t steps = images[0].dims[0];
    Hdf5VisitState floats;
    floats.demo = input.get();
    floats.steps = steps;
    floats.skip = m_options.images;
    if (m_canonicalizer.has_schema()) {
      hdf5_collect_pointers(m_canonicalizer.schema().to_json(), floats.pointers);
      hdf5_check(H5Ovisit2(input.get(), H5_INDEX_NAME, H5_ITER_INC, hdf5_visit_float_sets, &floats,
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
        cv::Mat image;
        if (!hdf5_read_step(images[i], static_cast<hsize_t>(task.step), image)) {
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
      nlohmann::json line = to_json(record);
      line["demo"] = path.substr(5);
      line["step"] = task.step;
      result.line = line.dump();
      // The record alone is the line without the two members (one dump, not two).
      result.record = hdf5_without_members(result.line, {"\"demo\":", "\"step\":"});
      result.line += '\n';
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
          hdf5_step_slab(set, static_cast<hsize_t>(result.step), file_space, memory_space);
          hdf5_check(H5Dwrite(outputs[i].get(), H5T_NATIVE_UCHAR, memory_space.get(),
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
      lines[static_cast<std::size_t>(result.step)] = std::move(result.record);
      record_file.write(result.line);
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
    Hdf5Id properties(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    H5Pset_obj_track_times(properties.get(), false);  // the same bytes at every run
    Hdf5Id dataset(H5Dcreate2(group, "eq_transforms", type.get(), space.get(), H5P_DEFAULT,
                              properties.get(), H5P_DEFAULT),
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

herr_t hdf5_list_datasets(hid_t, const char* name, const H5O_info_t* info, void* data) {
  if (info->type == H5O_TYPE_DATASET)
    static_cast<std::vector<std::string>*>(data)->push_back(name);
  return 0;
}

std::vector<std::string> hdf5_datasets(hid_t file, const std::string& path) {
  std::vector<std::string> names;
  hdf5_check(
      H5Ovisit2(file, H5_INDEX_NAME, H5_ITER_INC, hdf5_list_datasets, &names, H5O_INFO_BASIC),
      "cannot list the datasets of " + quote(path));
  return names;
}

// The first difference between two datasets of variable-length strings (eq_transforms), or
// nothing.
std::optional<std::string> hdf5_compare_strings(hid_t a, hid_t b, hid_t file_type, std::size_t n,
                                                const std::string& name) {
  Hdf5Id memory(H5Tcopy(H5T_C_S1), H5Tclose);
  hdf5_check(H5Tset_size(memory.get(), H5T_VARIABLE), "cannot read " + name);
  hdf5_check(H5Tset_cset(memory.get(), H5Tget_cset(file_type)), "cannot read " + name);
  std::vector<char*> va(n, nullptr), vb(n, nullptr);
  Hdf5Id space(H5Dget_space(a), H5Sclose);
  const bool read = H5Dread(a, memory.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, va.data()) >= 0 &&
                    H5Dread(b, memory.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, vb.data()) >= 0;
  std::optional<std::string> difference;
  for (std::size_t i = 0; read && i < n && !difference; ++i) {
    const std::string sa = va[i] ? va[i] : "", sb = vb[i] ? vb[i] : "";
    if (sa != sb) {
      difference = name + "[" + std::to_string(i) + "]: recorded " + sb +
                   ", canonicalizing again gives " + sa;
    }
  }
  H5Dvlen_reclaim(memory.get(), space.get(), H5P_DEFAULT, va.data());
  H5Dvlen_reclaim(memory.get(), space.get(), H5P_DEFAULT, vb.data());
  if (!read)
    throw Error("cannot read " + name);
  return difference;
}

// The first difference between two datasets of one path, or nothing: shape, type, then the
// values row by row (rows of the first dimension, in blocks of at most 8 MiB), bit for bit.
std::optional<std::string> hdf5_compare_dataset(hid_t fa, hid_t fb, const std::string& path) {
  const std::string name = quote(path);
  Hdf5Id a(H5Dopen2(fa, path.c_str(), H5P_DEFAULT), H5Dclose);
  Hdf5Id b(H5Dopen2(fb, path.c_str(), H5P_DEFAULT), H5Dclose);
  if (!a.valid() || !b.valid())
    throw Error("cannot open the dataset " + name);
  const auto dims = hdf5_dims(a.get());
  if (hdf5_dims(b.get()) != dims) {
    return name + " is " + hdf5_shape_text(hdf5_dims(b.get())) + ", canonicalizing again gives " +
           hdf5_shape_text(dims);
  }
  Hdf5Id ta(H5Dget_type(a.get()), H5Tclose);
  Hdf5Id tb(H5Dget_type(b.get()), H5Tclose);
  if (H5Tequal(ta.get(), tb.get()) <= 0)
    return name + " has another type";
  std::size_t n = 1;
  for (const hsize_t d : dims)
    n *= static_cast<std::size_t>(d);
  if (n == 0)
    return std::nullopt;
  if (H5Tis_variable_str(ta.get()) > 0)
    return hdf5_compare_strings(a.get(), b.get(), ta.get(), n, name);
  if (H5Tdetect_class(ta.get(), H5T_VLEN) > 0)
    throw Error("cannot compare " + name + ": it holds variable-length values");
  const std::size_t value_bytes = H5Tget_size(ta.get());
  if (dims.empty()) {
    std::string va(value_bytes, '\0'), vb(value_bytes, '\0');
    if (H5Dread(a.get(), ta.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, va.data()) < 0 ||
        H5Dread(b.get(), ta.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, vb.data()) < 0)
      throw Error("cannot read " + name);
    return va == vb ? std::nullopt : std::optional<std::string>(name + " holds another value");
  }
  const std::size_t row_bytes = value_bytes * (n / static_cast<std::size_t>(dims[0]));
  const hsize_t block =
      std::max<hsize_t>(1, (std::size_t(8) << 20) / std::max<std::size_t>(1, row_bytes));
  std::string va, vb;
  Hdf5Id space_a(H5Dget_space(a.get()), H5Sclose);
  Hdf5Id space_b(H5Dget_space(b.get()), H5Sclose);
  for (hsize_t row = 0; row < dims[0]; row += block) {
    std::vector<hsize_t> start(dims.size(), 0), count = dims;
    start[0] = row;
    count[0] = std::min(block, dims[0] - row);
    const std::size_t bytes = row_bytes * static_cast<std::size_t>(count[0]);
    va.resize(bytes);
    vb.resize(bytes);
    Hdf5Id memory(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr),
                  H5Sclose);
    for (hid_t space : {space_a.get(), space_b.get()})
      hdf5_check(
          H5Sselect_hyperslab(space, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr),
          "cannot read " + name);
    if (H5Dread(a.get(), ta.get(), memory.get(), space_a.get(), H5P_DEFAULT, va.data()) < 0 ||
        H5Dread(b.get(), ta.get(), memory.get(), space_b.get(), H5P_DEFAULT, vb.data()) < 0)
      throw Error("cannot read " + name);
    if (va != vb) {
      hsize_t r = 0;
      while (std::memcmp(va.data() + r * row_bytes, vb.data() + r * row_bytes, row_bytes) == 0)
        ++r;
      return name + " row " + std::to_string(row + r) + " differs";
    }
  }
  return std::nullopt;
}

// The first difference between two files' datasets (every dataset of either, by path; the
// attributes, copied from the input, are not compared), or nothing.
std::optional<std::string> hdf5_compare_files(const std::string& fresh,
                                              const std::string& existing) {
  Hdf5Id a(H5Fopen(fresh.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  Hdf5Id b(H5Fopen(existing.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!a.valid())
    throw Error("cannot open the fresh file for " + quote(existing));
  if (!b.valid())
    return "it is not an HDF5 file (cut short or not HDF5)";
  const std::vector<std::string> names = hdf5_datasets(a.get(), fresh);
  const std::vector<std::string> theirs = hdf5_datasets(b.get(), existing);
  for (const auto& name : names) {
    if (std::find(theirs.begin(), theirs.end(), name) == theirs.end())
      return "the dataset " + quote(name) + " is missing";
  }
  for (const auto& name : theirs) {
    if (std::find(names.begin(), names.end(), name) == names.end())
      return "the dataset " + quote(name) + " is not one canonicalizing again writes";
  }
  for (const auto& name : names) {
    if (auto difference = hdf5_compare_dataset(a.get(), b.get(), name))
      return difference;
  }
  return std::nullopt;
}

}  // namespace

int run_hdf5(const DatasetOptions& options) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors are ours to report, in one line
  const FormatRun format{"hdf5",
                         "each demo's listed image datasets, canonical, and the float datasets "
                         "the action schema names, in the canonical frame; eq_transforms added "
                         "to each demo; nothing else",
                         {},
                         hdf5_compare_files};
  return run_format(options, format, [&](const StepCanonicalizer& canonicalizer, int threads) {
    auto file = std::make_shared<Hdf5File>(options, canonicalizer, threads);
    return FileWork(
        [file](const std::string& input, const std::string& output, const std::string& records,
               batch::Progress& progress) { file->run(input, output, records, progress); });
  });
}

}  // namespace eq::dataset
