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

void* PluginLibrary::symbol(const char* name) const {
  return handle != nullptr ? dlsym(handle, name) : nullptr;
}

PluginLibrary open_plugin(const std::string& file_name, const std::string& what,
                          const char* version_symbol, int version,
                          const std::vector<const char*>& symbols,
                          const std::vector<std::string>& folders) {
  PluginLibrary library;
  std::vector<std::string> failures;
  for (const auto& folder : folders) {
    const std::string path = (std::filesystem::path(folder) / file_name).string();
    std::error_code error;
    if (!std::filesystem::is_regular_file(path, error)) {
      continue;
    }
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) {
      failures.push_back(dlerror());
      continue;
    }
    auto version_fn = reinterpret_cast<int (*)()>(dlsym(handle, version_symbol));
    const bool complete = std::all_of(symbols.begin(), symbols.end(),
                                      [&](const char* name) { return dlsym(handle, name); });
    if (version_fn == nullptr || !complete || version_fn() != version) {
      failures.push_back(path + " is of another version of eq-tools");
      dlclose(handle);
      continue;
    }
    library.path = path;
    library.handle = handle;
    return library;
  }
  library.problem = "the " + what + " plug-in " + file_name;
  if (failures.empty()) {
    library.problem += " was not found (searched: " + join(folders, ", ") + ")";
  } else {
    library.problem += " could not be loaded (" + join(failures, "; ") + ")";
  }
  return library;
}

ImgcodecsPlugin load_imgcodecs_plugin(const std::vector<std::string>& folders) {
  const PluginLibrary library =
      open_plugin(kImgcodecsPluginName, "imgcodecs", "eq_imgcodecs_abi_version",
                  plugin::kImgcodecsAbiVersion, {"eq_imgcodecs_decode"}, folders);
  ImgcodecsPlugin plugin;
  plugin.path = library.path;
  plugin.problem = library.problem;
  plugin.decode =
      reinterpret_cast<plugin::ImgcodecsDecodeFn>(library.symbol("eq_imgcodecs_decode"));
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
