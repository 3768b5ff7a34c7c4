#pragma once
// The plug-ins (eq/plugin/*_abi.hpp), found and loaded on first use: the imgcodecs plug-in here,
// the dnn plug-in by eq/score/dnn_plugin.hpp through open_plugin().
//
// Folders searched, in order: each folder of $EQ_PLUGIN_DIR (':'-separated); <folder of the
// running program>/plugins (the build tree: tools in <build>/, plug-ins in <build>/plugins);
// <folder of the program>/../lib/eq-tools (an installation); then the build tree's and the
// installation's plug-in folders compiled in (EQ_PLUGIN_BUILD_DIR, EQ_PLUGIN_INSTALL_DIR). The
// first eq_imgcodecs.so that loads (dlopen) and has our ABI version is used; one that does not is
// passed over and named in the message if none loads. Loading happens once per process, on the
// first frame in a format eq-tools does not decode itself, and is thread-safe.

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "eq/io/bytes.hpp"
#include "eq/io/frame.hpp"
#include "eq/plugin/imgcodecs_abi.hpp"

namespace eq::io {

constexpr const char* kImgcodecsPluginName = "eq_imgcodecs.so";

struct ImgcodecsPlugin {
  std::string path;     // the file loaded; empty when none was
  std::string problem;  // when none was: "the imgcodecs plug-in eq_imgcodecs.so was not found
                        // (searched: ...)" or why the ones found could not be loaded
  plugin::ImgcodecsDecodeFn decode = nullptr;

  bool loaded() const { return decode != nullptr; }
};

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

// Looks for the plug-in in `folders` and loads the first that works.
ImgcodecsPlugin load_imgcodecs_plugin(const std::vector<std::string>& folders);

// The process's plug-in: load_imgcodecs_plugin(plugin_search_path()) on the first call.
const ImgcodecsPlugin& imgcodecs_plugin();

// Decodes an image in a format other than PNG, JPEG and netpbm through `plugin` into `out`.
// Checks the size announced by headers it can read (TIFF, BMP, WebP) against `limits` before
// decoding, and the decoded size after. Throws eq::Error naming `what`:
//   "cannot decode 'x.tif': not PNG, JPEG or netpbm, and the imgcodecs plug-in
//    eq_imgcodecs.so was not found (searched: ...)" without the plug-in;
//   "'x' is not an image eq-tools can read (starts with bytes 3c 68 74 6d)" for bytes of no
//    known format that imgcodecs cannot decode either.
void decode_other(ByteSpan bytes, cv::Mat& out, const Limits& limits, const std::string& what,
                  const ImgcodecsPlugin& plugin = imgcodecs_plugin());

}  // namespace eq::io
