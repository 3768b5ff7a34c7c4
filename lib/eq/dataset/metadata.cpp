#include "eq/dataset/metadata.hpp"

#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>

#include "eq/dataset/shard.hpp"
#include "eq/error.hpp"
#include "eq/io/atomic_file.hpp"

namespace eq::dataset {
namespace {

std::optional<std::string> metadata_read_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in && !in.eof())
    throw Error("cannot read " + quote(path.string()));
  return text;
}

void metadata_put(const std::filesystem::path& target, const std::string& bytes, bool overwrite,
                  bool sync) {
  if (const auto existing = metadata_read_file(target)) {
    if (*existing == bytes)
      return;
    if (!overwrite) {
      throw Error(quote(target.string()) +
                  " exists already with other contents; not overwriting it (--overwrite "
                  "replaces it)");
    }
  }
  io::AtomicFile file(target.string(), true, sync);
  file.write(bytes);
  file.commit();
}

}  // namespace

void copy_metadata(const DatasetOptions& options, const std::vector<std::string>& names,
                   const action::Json& description) {
  namespace fs = std::filesystem;
  // The first file in name order (shard.hpp), so that every shard of a run copies the same.
  const fs::path folder = fs::path(shard_files(options.inputs, std::nullopt).at(0)).parent_path();
  for (const auto& name : names) {
    if (const auto bytes = metadata_read_file(folder / name))
      metadata_put(fs::path(options.out_dir) / name, *bytes, options.overwrite, options.fsync);
  }
  metadata_put(fs::path(options.out_dir) / "eq-dataset.json", description.dump(2) + "\n",
               options.overwrite, options.fsync);
}

action::Json describe_run(const DatasetOptions& options, const std::string& format,
                          const action::Json& schema) {
  action::Json d = action::Json::object();
  d["tool"] = "eq-dataset";
  d["format"] = format;
  d["images"] = options.images;
  d["group"] = options.orbit.group;
  d["canvas"] = options.orbit.canvas;
  d["fill"] = options.orbit.fill;
  d["interpolation"] = options.orbit.interpolation;
  d["disk_mask"] = options.orbit.disk_mask;
  d["translation"] = options.orbit.translation;
  d["scorer"] = options.scoring.scorer;
  d["action_schema"] = schema;
  d["records"] = "NAME.eq.jsonl beside each output NAME: one transform record per step";
  return d;
}

}  // namespace eq::dataset
