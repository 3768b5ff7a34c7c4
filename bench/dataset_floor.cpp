// eq_dataset_floor: the floors of eq-dataset's formats, for bench/dataset.sh.
//
//   eq_dataset_floor rlds [--png-level L] -i KEY... SHARD...
//       every step's images of the KEY features decoded and encoded again as PNG, with
//       eq-dataset rlds's codec and settings (io::decode_image, io::encode at level L, default
//       1): the work eq-dataset cannot avoid. The shards are read and their Examples parsed
//       untimed; only the decoding and encoding are timed.
//   eq_dataset_floor hdf5 -i KEY... FILE OUT
//       every step's hyperslab of the KEY datasets of every demo read from FILE and written to
//       the same dataset of OUT (created with the input's type, shape and creation properties,
//       as eq-dataset creates them), with eq-dataset hdf5's settings: no sieve buffer, one
//       hyperslab per step and call, a chunk cache that holds a step's chunks. Opening,
//       creating and the datasets' creation are untimed; the reads, the writes and the final
//       flush are timed.
//
// Prints one line on stdout: "STEPS steps WALL s CPU s BYTES bytes" (the timed work only; CPU
// is the thread's CPU time, user and system, which load from other processes disturbs least;
// BYTES the encoded images' total, for rlds, or the hyperslabs', for hdf5).
// Memory: one episode (rlds) or one step (hdf5) at a time. Errors: one line, exit 2.
#include <hdf5.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "eq/app/run_tool.hpp"
#include "eq/dataset/tfrecord.hpp"
#include "eq/error.hpp"
#include "eq/io/frame_reader.hpp"
#include "eq/io/frame_writer.hpp"
#include "tensorflow/core/example/example.pb.h"

namespace {

// Wall and CPU seconds of the timed sections.
class Stopwatch {
 public:
  void start() {
    m_wall0 = std::chrono::steady_clock::now();
    m_cpu0 = cpu_seconds();
  }
  void stop() {
    m_wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - m_wall0).count();
    m_cpu += cpu_seconds() - m_cpu0;
  }
  void print(long steps, unsigned long long bytes) const {
    std::printf("%ld steps %.6f s %.6f s %llu bytes\n", steps, m_wall, m_cpu, bytes);
  }

 private:
  static double cpu_seconds() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
  }
  std::chrono::steady_clock::time_point m_wall0;
  double m_cpu0 = 0.0;
  double m_wall = 0.0;
  double m_cpu = 0.0;
};

long rlds_floor(const std::vector<std::string>& keys, int level,
                const std::vector<std::string>& shards, Stopwatch& watch,
                unsigned long long& total) {
  long steps = 0;
  std::string encoded;
  eq::io::WriteOptions options;
  options.format = eq::io::Format::png;
  options.png_level = level;
  for (const auto& shard : shards) {
    eq::dataset::TfRecordReader reader(shard);
    while (auto data = reader.next()) {
      tensorflow::Example example;
      if (!example.ParseFromString(*data))
        throw eq::Error(reader.where() + " is not a tf.train.Example");
      const auto& features = example.features().feature();
      std::vector<const tensorflow::BytesList*> lists;
      for (const auto& key : keys) {
        const auto found = features.find(key);
        if (found == features.end() || !found->second.has_bytes_list())
          throw eq::Error(reader.where() + " has no bytes feature " + eq::quote(key));
        lists.push_back(&found->second.bytes_list());
      }
      watch.start();
      for (int step = 0; step < lists[0]->value_size(); ++step) {
        for (std::size_t i = 0; i < lists.size(); ++i) {
          const std::string& bytes = lists[i]->value(step);
          const eq::io::ByteSpan span(reinterpret_cast<const unsigned char*>(bytes.data()),
                                      bytes.size());
          const cv::Mat image = eq::io::decode_image(span, {}, reader.where()).image;
          eq::io::encode(image, options, encoded);
          total += encoded.size();
        }
        ++steps;
      }
      watch.stop();
    }
  }
  return steps;
}

// An HDF5 identifier closed by its close function when this goes (movable, not copyable).
class Hdf5Closer {
 public:
  Hdf5Closer(herr_t (*closer)(hid_t), hid_t held) : close(closer), id(held) {}
  Hdf5Closer(Hdf5Closer&& other) noexcept : close(other.close), id(other.id) { other.id = -1; }
  Hdf5Closer(const Hdf5Closer&) = delete;
  Hdf5Closer& operator=(const Hdf5Closer&) = delete;
  Hdf5Closer& operator=(Hdf5Closer&&) = delete;
  ~Hdf5Closer() {
    if (id >= 0)
      close(id);
  }
  herr_t (*close)(hid_t);
  hid_t id;
};

void hdf5_ok(herr_t status, const std::string& what) {
  if (status < 0)
    throw eq::Error("HDF5 failed: " + what);
}

hid_t hdf5_valid(hid_t id, const std::string& what) {
  if (id < 0)
    throw eq::Error("HDF5 failed: " + what);
  return id;
}

// eq-dataset hdf5's dataset access: for a chunked dataset, a chunk cache of twice the chunks
// one step's slab touches (lib/eq/dataset/hdf5.cpp, hdf5_step_access).
hid_t floor_step_access(hid_t dataset, const std::vector<hsize_t>& dims) {
  const hid_t access = H5Pcreate(H5P_DATASET_ACCESS);
  const Hdf5Closer create{H5Pclose, H5Dget_create_plist(dataset)};
  if (H5Pget_layout(create.id) != H5D_CHUNKED)
    return access;
  std::vector<hsize_t> chunk(dims.size(), 1);
  H5Pget_chunk(create.id, static_cast<int>(chunk.size()), chunk.data());
  const Hdf5Closer type{H5Tclose, H5Dget_type(dataset)};
  std::size_t chunks = 1, chunk_bytes = H5Tget_size(type.id);
  for (std::size_t d = 0; d < dims.size(); ++d) {
    chunk_bytes *= static_cast<std::size_t>(std::max<hsize_t>(chunk[d], 1));
    if (d > 0)
      chunks *= static_cast<std::size_t>((dims[d] + chunk[d] - 1) / std::max<hsize_t>(chunk[d], 1));
  }
  H5Pset_chunk_cache(access, 100 * 2 * chunks + 1,
                     std::max<std::size_t>(2 * chunks * chunk_bytes, 1 << 20), 1.0);
  return access;
}

herr_t floor_list_demos(hid_t, const char* name, const H5L_info_t*, void* data) {
  if (std::string(name).rfind("demo_", 0) == 0)
    static_cast<std::vector<std::string>*>(data)->push_back(name);
  return 0;
}

// Makes every group of `path` ("data/demo_0/obs") in `file` that is missing.
void floor_make_groups(hid_t file, const std::string& path) {
  for (std::size_t slash = path.find('/'); slash != std::string::npos;
       slash = path.find('/', slash + 1)) {
    const std::string group = path.substr(0, slash);
    if (H5Lexists(file, group.c_str(), H5P_DEFAULT) <= 0)
      Hdf5Closer{H5Gclose,
                 hdf5_valid(H5Gcreate2(file, group.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                            "creating " + group)};
  }
}

long hdf5_floor(const std::vector<std::string>& keys, const std::string& input,
                const std::string& output, Stopwatch& watch, unsigned long long& total) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const Hdf5Closer access{H5Pclose, H5Pcreate(H5P_FILE_ACCESS)};
  hdf5_ok(H5Pset_sieve_buf_size(access.id, 0), "setting the sieve buffer");
  const Hdf5Closer in{
      H5Fclose, hdf5_valid(H5Fopen(input.c_str(), H5F_ACC_RDONLY, access.id), "opening " + input)};
  Hdf5Closer out{H5Fclose,
                 hdf5_valid(H5Fcreate(output.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, access.id),
                            "creating " + output)};
  std::vector<std::string> demos;
  {
    const Hdf5Closer data{H5Gclose, hdf5_valid(H5Gopen2(in.id, "data", H5P_DEFAULT), "data")};
    hsize_t index = 0;
    H5Literate(data.id, H5_INDEX_NAME, H5_ITER_INC, &index, floor_list_demos, &demos);
  }
  long steps = 0;
  std::vector<unsigned char> buffer;
  for (const auto& demo : demos) {
    struct Set {
      Hdf5Closer from{H5Dclose, -1}, to{H5Dclose, -1};
      std::vector<hsize_t> dims;
    };
    std::vector<Set> sets;
    for (const auto& key : keys) {
      const std::string path = "data/" + demo + "/" + key;
      Set set;
      hid_t probe = hdf5_valid(H5Dopen2(in.id, path.c_str(), H5P_DEFAULT), "opening " + path);
      {
        const Hdf5Closer space{H5Sclose, H5Dget_space(probe)};
        set.dims.resize(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space.id)));
        H5Sget_simple_extent_dims(space.id, set.dims.data(), nullptr);
      }
      const Hdf5Closer dataset_access{H5Pclose, floor_step_access(probe, set.dims)};
      const Hdf5Closer type{H5Tclose, H5Dget_type(probe)};
      const Hdf5Closer space{H5Sclose, H5Dget_space(probe)};
      const Hdf5Closer create{H5Pclose, H5Dget_create_plist(probe)};
      H5Pset_obj_track_times(create.id, false);
      H5Dclose(probe);
      set.from.id = hdf5_valid(H5Dopen2(in.id, path.c_str(), dataset_access.id), path);
      floor_make_groups(out.id, path);
      set.to.id = hdf5_valid(H5Dcreate2(out.id, path.c_str(), type.id, space.id, H5P_DEFAULT,
                                        create.id, dataset_access.id),
                             "creating " + path);
      sets.push_back(std::move(set));
    }
    const hsize_t demo_steps = sets.at(0).dims.at(0);
    watch.start();
    for (hsize_t step = 0; step < demo_steps; ++step) {
      for (const auto& set : sets) {
        std::vector<hsize_t> start(set.dims.size(), 0), count = set.dims;
        start[0] = step;
        count[0] = 1;
        std::size_t bytes = 1;
        for (const hsize_t c : count)
          bytes *= static_cast<std::size_t>(c);
        buffer.resize(bytes);
        total += bytes;
        const Hdf5Closer file_space{H5Sclose, H5Dget_space(set.from.id)};
        H5Sselect_hyperslab(file_space.id, H5S_SELECT_SET, start.data(), nullptr, count.data(),
                            nullptr);
        const Hdf5Closer memory_space{
            H5Sclose, H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr)};
        hdf5_ok(H5Dread(set.from.id, H5T_NATIVE_UCHAR, memory_space.id, file_space.id, H5P_DEFAULT,
                        buffer.data()),
                "reading " + demo);
        hdf5_ok(H5Dwrite(set.to.id, H5T_NATIVE_UCHAR, memory_space.id, file_space.id, H5P_DEFAULT,
                         buffer.data()),
                "writing " + demo);
      }
      ++steps;
    }
    watch.stop();
  }
  watch.start();
  hdf5_ok(H5Fflush(out.id, H5F_SCOPE_GLOBAL), "flushing " + output);
  H5Fclose(out.id);
  out.id = -1;
  watch.stop();
  return steps;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"The codec and hyperslab floors of eq-dataset's formats.", "eq_dataset_floor"};
  app.require_subcommand(1);
  std::vector<std::string> keys;
  int level = 1;
  std::vector<std::string> shards;
  CLI::App* rlds = app.add_subcommand("rlds", "PNG decode and encode of the shards' images");
  rlds->add_option("-i,--image", keys, "image feature")->required()->allow_extra_args(false);
  rlds->add_option("--png-level", level, "PNG level of the encoding (eq-dataset's default 1)");
  rlds->add_option("SHARD", shards, "TFRecord shards")->required();
  std::string input, output;
  CLI::App* hdf5 = app.add_subcommand("hdf5", "the steps' hyperslabs read and written");
  hdf5->add_option("-i,--image", keys, "image dataset below a demo")
      ->required()
      ->allow_extra_args(false);
  hdf5->add_option("FILE", input, "HDF5 file")->required();
  hdf5->add_option("OUT", output, "the file to write")->required();
  return eq::app::run_tool(app, argc, argv, [&] {
    Stopwatch watch;
    unsigned long long bytes = 0;
    const long steps = rlds->parsed() ? rlds_floor(keys, level, shards, watch, bytes)
                                      : hdf5_floor(keys, input, output, watch, bytes);
    watch.print(steps, bytes);
    return 0;
  });
}
