#pragma once
// PNG from and to memory, through libpng and libdeflate.
//
// Decoding gives the file's channels in the file's order: gray, gray+alpha, RGB or RGBA, 8- or
// 16-bit (16-bit samples in host byte order). Palettes become RGB, bit depths below 8 are scaled
// to 8 bits, and a tRNS chunk becomes an alpha channel (so a palette with transparency gives
// RGBA, like OpenCV; a gray or RGB image with tRNS gains alpha too, which OpenCV drops for
// gray). Gamma, colour-space and text chunks are ignored: the samples are returned as stored.
// Interlaced images are de-interlaced. CRC errors and corrupt compressed data are errors, and
// so is data after the end of the compressed stream. The common case (8- or 16-bit gray,
// gray+alpha, RGB or RGBA, not interlaced, no palette, no tRNS) is inflated by libdeflate and
// unfiltered here (on a 224x224 photo with Paeth rows, 7.8 M instructions where libpng took
// 10.0 M; Paeth unfiltering is most of it); every other file, and any
// damaged one, is read by libpng, so the outcome is the same either way.
//
// Encoding writes gray, gray+alpha, RGB or RGBA at 8 or 16 bits, not interlaced, no ancillary
// chunks. `level` 1 (the default of WriteOptions) is OpenCV's default setting, the Sub filter on
// every row, compressed by libdeflate at its level 1 instead of zlib's Z_RLE strategy: on
// 224x224 crops of the sample photos the compression takes 1.1 ms instead of 2.0 ms, for files
// of the same size (0.1 % smaller). It is written without libpng, whose per-row filtering cost
// as much again. (Zlib level 1 with adaptive filters, what OpenCV does for an explicit level 1,
// was 4.5 times slower than Z_RLE for files 0.4 % smaller; the Paeth filter or adaptive
// filters save 4-5 % at 1.3-1.7 times the time.) Level 0 stores the pixels uncompressed
// (filter None, stored deflate blocks written by libdeflate, without libpng as level 1): files
// of the raw size plus 0.1 %, for writers that trade space for time (eq-dataset rlds
// --png-level 0); levels 2 to 9 use that zlib level through libpng with adaptive filters and
// the default strategy (a little smaller, many times slower).

#include <opencv2/core.hpp>
#include <string>

#include "eq/io/bytes.hpp"
#include "eq/io/frame.hpp"

namespace eq::io {

// Decodes the PNG that `bytes` holds (bytes after its IEND chunk are ignored) into `out`.
// Throws eq::Error naming `what` when the data is not a valid PNG, is truncated, or announces
// more pixels than `limits` allow (checked before any pixel memory is allocated).
void decode_png(ByteSpan bytes, cv::Mat& out, const Limits& limits = {},
                const std::string& what = "the image");

// Replaces `out` with the PNG encoding of `image` (8- or 16-bit, 1 to 4 channels; any other
// image is an eq::Error). `level` is clamped to 0..9.
void encode_png(const cv::Mat& image, int level, std::string& out);

}  // namespace eq::io
