#pragma once
// JPEG from and to memory, through libjpeg-turbo.
//
// Decoding: a gray JPEG gives gray, YCbCr and RGB give RGB, CMYK and YCCK give RGB by OpenCV's
// formula for Adobe's inverted CMYK (r = k - (255 - c) * k / 256, likewise g from m and b from
// y). The IDCT and upsampling are libjpeg's defaults (JDCT_ISLOW, fancy upsampling), as in
// OpenCV, so the pixels equal cv::imread's up to differences of library builds. Unlike OpenCV, a
// truncated JPEG (libjpeg's "premature end of data") is an error rather than an image padded with
// gray, and so is a second JPEG after the first one's end-of-image marker in the same bytes (the
// frame reader cuts a JPEG stream into frames at each end-of-image marker first).
//
// Encoding: 8-bit gray or RGB, baseline, with libjpeg's defaults (4:2:0 chroma subsampling for
// RGB, as OpenCV), `quality` clamped to 1..100.

#include <opencv2/core.hpp>
#include <string>

#include "eq/io/bytes.hpp"
#include "eq/io/frame.hpp"

namespace eq::io {

// Decodes the JPEG that `bytes` holds into `out`. Throws eq::Error naming `what` when the data
// is not a valid JPEG, is truncated, or announces more pixels than `limits` allow (checked
// before any pixel memory is allocated).
void decode_jpeg(ByteSpan bytes, cv::Mat& out, const Limits& limits = {},
                 const std::string& what = "the image");

// Replaces `out` with the JPEG encoding of `image` (8-bit, 1 or 3 channels; any other image is
// an eq::Error).
void encode_jpeg(const cv::Mat& image, int quality, std::string& out);

}  // namespace eq::io
