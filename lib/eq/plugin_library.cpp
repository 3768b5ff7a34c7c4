#include "eq/plugin_library.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "eq/error.hpp"

namespace eq {
namespace {

std::string joined_folders(const std::vector<std::string>& parts, const char* separator) {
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
    library.problem += " was not found (searched: " + joined_folders(folders, ", ") + ")";
  } else {
    library.problem += " could not be loaded (" + joined_folders(failures, "; ") + ")";
  }
  return library;
}

}  // namespace eq
