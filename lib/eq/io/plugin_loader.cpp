#include "eq/io/plugin_loader.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "eq/error.hpp"
#include "eq/io/codec.hpp"

namespace eq::io {
namespace {

std::string join(const std::vector<std::string>& parts, const char* separator) {
  std::string text;
  for (const auto& part : parts) {
    text += (text.empty() ? "" : separator) + part;
  }
  return text;
}

}  // namespace

std::vector<std::string> plugin_search_path() {
  std::vector<std::string> folders;
  const auto add = [&](const std::string& folder) {
    if (!folder.empty() && std::find(folders.begin(), folders.end(), folder) == folders.end()) {
      folders.push_back(folder);
    }
  };
  if (const char* env = std::getenv("EQ_PLUGIN_DIR")) {
    std::string list = env;
    for (std::size_t start = 0; start <= list.size();) {
      const std::size_t end = std::min(list.find(':', start), list.size());
      add(list.substr(start, end - start));
      start = end + 1;
    }
  }
  std::error_code error;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", error);
  if (!error) {
    add((exe.parent_path() / "plugins").string());
    add((exe.parent_path().parent_path() / "lib" / "eq-tools").string());
  }
  add(EQ_PLUGIN_BUILD_DIR);
  add(EQ_PLUGIN_INSTALL_DIR);
  return folders;
}

ImgcodecsPlugin load_imgcodecs_plugin(const std::vector<std::string>& folders) {
  ImgcodecsPlugin plugin;
  std::vector<std::string> failures;
  for (const auto& folder : folders) {
    const std::string path = (std::filesystem::path(folder) / kImgcodecsPluginName).string();
    std::error_code error;
    if (!std::filesystem::is_regular_file(path, error)) {
      continue;
    }
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) {
      failures.push_back(dlerror());
      continue;
    }
    auto version =
        reinterpret_cast<plugin::ImgcodecsAbiVersionFn>(dlsym(handle, "eq_imgcodecs_abi_version"));
    auto decode = reinterpret_cast<plugin::ImgcodecsDecodeFn>(dlsym(handle, "eq_imgcodecs_decode"));
    if (version == nullptr || decode == nullptr || version() != plugin::kImgcodecsAbiVersion) {
      failures.push_back(path + " is of another version of eq-tools");
      dlclose(handle);
      continue;
    }
    plugin.path = path;
    plugin.decode = decode;
    return plugin;
  }
  plugin.problem = std::string("the imgcodecs plug-in ") + kImgcodecsPluginName;
  if (failures.empty()) {
    plugin.problem += " was not found (searched: " + join(folders, ", ") + ")";
  } else {
    plugin.problem += " could not be loaded (" + join(failures, "; ") + ")";
  }
  return plugin;
}

const ImgcodecsPlugin& imgcodecs_plugin() {
  static const ImgcodecsPlugin plugin = load_imgcodecs_plugin(plugin_search_path());
  return plugin;
}

void decode_other(ByteSpan bytes, cv::Mat& out, const Limits& limits, const std::string& what,
                  const ImgcodecsPlugin& plugin) {
  if (bytes.empty()) {
    throw Error(what + " is empty");
  }
  const ForeignHeader header = probe_foreign(bytes);
  const std::string start = "starts with bytes " + hex_bytes(bytes);
  if (header.width && header.height) {
    check_pixel_limit(*header.width, *header.height, limits, what);
  }
  if (!plugin.loaded()) {
    throw Error("cannot decode " + what + ": not PNG, JPEG or netpbm" +
                (header.kind.empty() ? " (it " + start + ")" : "") + ", and " + plugin.problem);
  }
  plugin::ImgcodecsResult result;
  cv::Mat image;
  plugin.decode(bytes.data(), bytes.size(), limits.max_pixels, &image, &result);
  if (result.status == plugin::kImgcodecsTooLarge) {
    check_pixel_limit(result.width, result.height, limits, what);
  }
  if (result.status != plugin::kImgcodecsDecoded) {
    if (header.kind.empty()) {
      throw Error(what + " is not an image eq-tools can read (" + start + ")");
    }
    throw Error("cannot decode " + what + " (" + header.kind + "): " + result.message);
  }
  check_frame_type(image, what);
  out = image;
}

}  // namespace eq::io
