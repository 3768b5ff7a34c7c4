#pragma once
// PAM (netpbm P7) from and to memory; the format itself is in netpbm.hpp.
//
// Reading takes DEPTH 1 to 4 with maxval up to 65535, keeping TUPLTYPE. Writing gives maxval
// 255 or 65535 and the TUPLTYPE of the channel count: GRAYSCALE, GRAYSCALE_ALPHA, RGB or
// RGB_ALPHA, channels in that order (R, G, B, A; not OpenCV's B, G, R, A).

#include <opencv2/core.hpp>
#include <string>

#include "eq/io/bytes.hpp"
#include "eq/io/frame.hpp"

namespace eq::io {

// Decodes the PAM image at the start of `bytes` into `out` (and its TUPLTYPE into
// `tuple_type`, when given); throws eq::Error naming `what` when it is not one, is bad or
// truncated, or is larger than `limits` allow.
void decode_pam(ByteSpan bytes, cv::Mat& out, std::string* tuple_type = nullptr,
                const Limits& limits = {}, const std::string& what = "the image");

// Replaces `out` with the PAM encoding of `image` (8- or 16-bit, 1 to 4 channels; any other
// image is an eq::Error).
void encode_pam(const cv::Mat& image, std::string& out);

// GRAYSCALE, GRAYSCALE_ALPHA, RGB or RGB_ALPHA for 1 to 4 channels.
const char* pam_tuple_type(int channels);

}  // namespace eq::io
