#pragma once
// The C interface of the imgcodecs plug-in, eq_imgcodecs.so (eq_imgcodecs.cpp).
//
// The tools do not link OpenCV's imgcodecs: it loads about 140 shared libraries and costs
// 150-220 ms of start-up (shared/reference/platform-notes.md). Formats eq-tools does not decode
// itself (TIFF, BMP, WebP, OpenEXR, ...) reach imgcodecs through this plug-in, which
// eq/io/imgcodecs_plugin.hpp loads with dlopen on first use. The plug-in and the program link the
// same libopencv_core, so a cv::Mat crosses the boundary as it is. The functions never throw.

#include <cstddef>
#include <cstdint>

namespace cv {
class Mat;
}

namespace eq::plugin {

constexpr int kImgcodecsAbiVersion = 1;

enum ImgcodecsStatus : int {
  kImgcodecsDecoded = 0,
  kImgcodecsFailed = 1,    // imgcodecs could not decode the bytes; `message` says why
  kImgcodecsTooLarge = 2,  // the image has more than max_pixels pixels; see width and height
};

struct ImgcodecsResult {
  int status = kImgcodecsFailed;
  std::uint64_t width = 0;  // the image's size, for kImgcodecsTooLarge
  std::uint64_t height = 0;
  char message[512] = {};
};

extern "C" {
// The plug-in's kImgcodecsAbiVersion; the loader refuses a plug-in of another version.
int eq_imgcodecs_abi_version();
// Decodes the `size` bytes at `data` with cv::imdecode(IMREAD_UNCHANGED) into `*out`, with the
// channels in the file's order (RGB, RGBA; imgcodecs's BGR is swapped back), and fills `result`.
void eq_imgcodecs_decode(const unsigned char* data, std::size_t size, std::uint64_t max_pixels,
                         cv::Mat* out, ImgcodecsResult* result);
}

using ImgcodecsAbiVersionFn = int (*)();
using ImgcodecsDecodeFn = void (*)(const unsigned char*, std::size_t, std::uint64_t, cv::Mat*,
                                   ImgcodecsResult*);

}  // namespace eq::plugin
