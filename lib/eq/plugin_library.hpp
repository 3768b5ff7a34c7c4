#pragma once
// Finding and opening the plug-ins (eq/plugin/*_abi.hpp: imgcodecs, dnn, imgproc, TorchScript),
// shared objects that are loaded with dlopen when a tool first needs them, so that a tool that
// does not use them neither links nor loads what they wrap. Each plug-in's own loader
// (io/imgcodecs_plugin.hpp, score/dnn_plugin.hpp, imgproc.hpp, score/torch_plugin.hpp) calls
// open_plugin() once per process.
//
// Folders searched, in order: each folder of $EQ_PLUGIN_DIR (':'-separated); <folder of the
// running program>/plugins (the build tree: tools in <build>/, plug-ins in <build>/plugins);
// <folder of the program>/../lib/eq-tools (an installation); then the build tree's and the
// installation's plug-in folders compiled in (EQ_PLUGIN_BUILD_DIR, EQ_PLUGIN_INSTALL_DIR). The
// first file of the plug-in's name that loads and has our ABI version is used; one that does
// not is passed over and named in the message if none loads.

#include <string>
#include <vector>

namespace eq {

// The folders searched, in order, without duplicates.
std::vector<std::string> plugin_search_path();

// A plug-in's shared object, opened with dlopen(RTLD_NOW | RTLD_LOCAL) and never closed.
struct PluginLibrary {
  std::string path;     // the file loaded; empty when none was
  std::string problem;  // when none was: "the <what> plug-in <file> was not found (searched:
                        // ...)" or "... could not be loaded (<why, for each file found>)"
  void* handle = nullptr;

  bool loaded() const { return handle != nullptr; }
  // The address of `name` in the loaded library (which must have it: see open_plugin).
  void* symbol(const char* name) const;
};

// Opens the first `file_name` in `folders` that loads, has every one of `symbols`, and whose
// `int version_symbol()` returns `version`; `what` names the plug-in in `problem` ("imgcodecs").
PluginLibrary open_plugin(const std::string& file_name, const std::string& what,
                          const char* version_symbol, int version,
                          const std::vector<const char*>& symbols,
                          const std::vector<std::string>& folders);

}  // namespace eq
