#pragma once
// PBM, PGM and PPM (netpbm P1-P6) from and to memory; the format itself is in netpbm.hpp.
//
// Reading takes any of P1-P6, plain or binary, with maxval up to 65535. Writing gives P5 (gray)
// or P6 (RGB), maxval 255 for 8-bit and 65535 for 16-bit images, 16-bit samples big-endian.

#include <opencv2/core.hpp>
#include <string>

#include "eq/io/bytes.hpp"
#include "eq/io/frame.hpp"

namespace eq::io {

// Decodes the P1-P6 image at the start of `bytes` into `out`; throws eq::Error naming `what`
// when it is not one, is bad or truncated, or is larger than `limits` allow.
void decode_pnm(ByteSpan bytes, cv::Mat& out, const Limits& limits = {},
                const std::string& what = "the image");

// Replaces `out` with the P5 or P6 encoding of `image` (8- or 16-bit, 1 or 3 channels; any
// other image is an eq::Error).
void encode_pnm(const cv::Mat& image, std::string& out);

}  // namespace eq::io
