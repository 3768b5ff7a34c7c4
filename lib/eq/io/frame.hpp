#pragma once
// Frames and image formats.
//
// A frame is one image of a stream. In memory it is a cv::Mat of 8-bit, 16-bit or 32-bit float
// samples with 1 to 4 channels, in the file's channel order (gray, gray+alpha, RGB, RGBA; never
// OpenCV's BGR). Formats eq-tools reads and writes natively, without OpenCV's imgcodecs:
//   png   8- and 16-bit, gray, gray+alpha, RGB, RGBA (palettes are expanded on reading)
//   jpeg  8-bit gray or RGB (lossy; a single image, not a stream)
//   pnm   P1-P6 on reading; P5 (gray) or P6 (RGB) on writing, maxval 255 or 65535
//   pam   P7 with DEPTH 1-4 and maxval up to 65535, TUPLTYPE kept on reading
//   pfm   32-bit float, 1 (Pf) or 3 (PF) channels, stored bottom-to-top as the format says
// Any other format (TIFF, BMP, WebP, ...) is decoded through OpenCV's imgcodecs, reached via a
// plug-in loaded only when such a file is met, and is written as png (or pfm for float).

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace eq::io {

enum class Format { png, jpeg, pnm, pam, pfm, other };

// Parses "png", "jpeg" (or "jpg"), "pnm", "pam", "pfm"; throws eq::UsageError otherwise.
Format parse_format(const std::string& name);
std::string to_string(Format format);
std::vector<std::string> format_names();

// The format a file name's extension asks for (.png, .jpg/.jpeg, .pgm/.ppm/.pnm/.pbm, .pam,
// .pfm); png for any other name.
Format format_for_path(const std::string& path);

// The format to write `image` in when the input came as `input`: the same format when it can
// hold the image, else png (8/16-bit) or pfm (float). Throws eq::Error when none can.
Format output_format(Format input, const cv::Mat& image);

struct Frame {
  cv::Mat image;
  Format format = Format::png;
};

struct Limits {
  // A frame whose header announces more pixels is refused before anything is allocated.
  std::uint64_t max_pixels = std::uint64_t(1) << 28;
};

}  // namespace eq::io
