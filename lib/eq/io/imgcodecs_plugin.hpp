#pragma once
// The imgcodecs plug-in (eq/plugin/imgcodecs_abi.hpp): OpenCV's imgcodecs behind eq_imgcodecs.so,
// for the image formats eq-tools does not decode itself. Found and loaded like every plug-in
// (eq/plugin_library.hpp), once per process, on the first frame in such a format, thread-safely.

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "eq/io/bytes.hpp"
#include "eq/io/frame.hpp"
#include "eq/plugin/imgcodecs_abi.hpp"
#include "eq/plugin_library.hpp"

namespace eq::io {

constexpr const char* kImgcodecsPluginName = "eq_imgcodecs.so";

struct ImgcodecsPlugin {
  std::string path;     // the file loaded; empty when none was
  std::string problem;  // when none was: "the imgcodecs plug-in eq_imgcodecs.so was not found
                        // (searched: ...)" or why the ones found could not be loaded
  plugin::ImgcodecsDecodeFn decode = nullptr;

  bool loaded() const { return decode != nullptr; }
};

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
