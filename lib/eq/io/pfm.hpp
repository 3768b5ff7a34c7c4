#pragma once
// PFM (Pf gray, PF RGB; 32-bit float) from and to memory; the format itself is in netpbm.hpp.
//
// The file stores rows bottom to top; in memory the image is top to bottom, like every other
// frame. Reading takes either byte order (the sign of the scale) and ignores the scale's
// magnitude. Writing gives scale -1 (little-endian) on little-endian hosts, 1 otherwise.

#include <opencv2/core.hpp>
#include <string>

#include "eq/io/bytes.hpp"
#include "eq/io/frame.hpp"

namespace eq::io {

// Decodes the PFM image at the start of `bytes` into `out` (CV_32FC1 or CV_32FC3); throws
// eq::Error naming `what` when it is not one, is bad or truncated, or is larger than `limits`
// allow.
void decode_pfm(ByteSpan bytes, cv::Mat& out, const Limits& limits = {},
                const std::string& what = "the image");

// Replaces `out` with the PFM encoding of `image` (32-bit float, 1 or 3 channels; any other
// image is an eq::Error).
void encode_pfm(const cv::Mat& image, std::string& out);

}  // namespace eq::io
