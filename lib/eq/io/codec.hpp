#pragma once
// What every codec shares: recognising a format by its magic bytes, the pixel limit checked
// before anything is allocated, and output images that reuse their memory.
//
// Codecs decode from memory into a cv::Mat `out` given by the caller. prepare_image() keeps
// out's buffer when it has the right size and type and nobody else holds it, so a frame reader
// that hands out frames one at a time touches fresh memory only once per stream (first touch of
// a page costs about 14 us here; platform-notes.md). `what` names the image in messages:
// "frame 3 of 'x.pam'".

#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "eq/io/bytes.hpp"
#include "eq/io/frame.hpp"

namespace eq::io {

// The format whose magic bytes begin `bytes`: png (89 50 4e 47 0d 0a 1a 0a), jpeg (ff d8 ff),
// pnm ("P1".."P6" then whitespace), pam ("P7" then whitespace), pfm ("Pf"/"PF" then
// whitespace); other for anything else, including too few bytes to tell.
Format sniff_format(ByteSpan bytes);

// What the leading bytes of an image in another format say, when they say it: the format's
// name ("TIFF", "BMP", "WebP", ...) and the size its header announces.
struct ForeignHeader {
  std::string kind;  // empty when the bytes are of no format eq-tools knows of
  std::optional<std::uint64_t> width;
  std::optional<std::uint64_t> height;
};
ForeignHeader probe_foreign(ByteSpan bytes);

// Throws eq::Error unless width * height <= limits.max_pixels: "<what> announces 100000x100000
// pixels (10000000000), more than the limit of 268435456 pixels".
void check_pixel_limit(std::uint64_t width, std::uint64_t height, const Limits& limits,
                       const std::string& what);

// Gives `out` rows x cols of `type`, continuous, reusing its memory when it has that size and
// type and is not shared with another cv::Mat.
void prepare_image(cv::Mat& out, int rows, int cols, int type);

// Throws eq::Error unless `image` is 8-bit, 16-bit or 32-bit float with 1 to 4 channels.
void check_frame_type(const cv::Mat& image, const std::string& what);

}  // namespace eq::io
