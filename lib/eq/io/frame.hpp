#pragma once
// Frames and image formats.
//
// A frame is one image of a stream. In memory it is a cv::Mat of 8-bit, 16-bit or 32-bit float
// samples with 1 to 4 channels, in the file's channel order (gray, gray+alpha, RGB, RGBA; never
// OpenCV's BGR). 16-bit samples are in host byte order. Formats eq-tools reads and writes
// natively, without OpenCV's imgcodecs:
//   png   8- and 16-bit, gray, gray+alpha, RGB, RGBA (palettes, low bit depths and tRNS
//         transparency are expanded on reading; gamma and colour chunks are ignored)
//   jpeg  8-bit gray or RGB (lossy; a single image, not a stream; CMYK is read as RGB)
//   pnm   P1-P6 on reading; P5 (gray) or P6 (RGB) on writing, maxval 255 or 65535
//   pam   P7 with DEPTH 1-4 and maxval up to 65535, TUPLTYPE kept on reading
//   pfm   32-bit float, 1 (Pf) or 3 (PF) channels, stored bottom-to-top as the format says
// Netpbm samples with a maxval other than 255 or 65535 are scaled to the full range of their
// depth (maxval < 256: 8-bit, else 16-bit), v * 255 / maxval rounded, as netpbm reads them.
// Any other format (TIFF, BMP, WebP, ...) is decoded through OpenCV's imgcodecs, reached via a
// plug-in loaded only when such a file is met (imgcodecs_plugin.hpp), and is written as png (or
// pfm for float).
//
// Streams (conventions section 6): concatenated PNG and netpbm frames are self-delimiting; a
// JPEG or other image extends to the end of its input.

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace eq::io {

enum class Format { png, jpeg, pnm, pam, pfm, other };

// Parses "png", "jpeg" (or "jpg"), "pnm", "pam", "pfm"; throws eq::UsageError otherwise.
Format parse_format(const std::string& name);
std::string to_string(Format format);
// The formats eq-tools writes: png, jpeg, pnm, pam, pfm.
std::vector<std::string> format_names();

// The format a file name's extension asks for (.png, .jpg/.jpeg, .pgm/.ppm/.pnm/.pbm, .pam,
// .pfm), compared without regard to case; png for any other name.
Format format_for_path(const std::string& path);

// True when `format` can be written holding `image` exactly (its depth and channel count):
//   png, pam  8- or 16-bit, 1 to 4 channels
//   pnm       8- or 16-bit, 1 or 3 channels
//   jpeg      8-bit, 1 or 3 channels (lossy)
//   pfm       32-bit float, 1 or 3 channels
bool can_hold(Format format, const cv::Mat& image);

// Throws eq::Error unless can_hold(format, image), naming the image's type and the formats that
// can hold it.
void check_can_hold(Format format, const cv::Mat& image);

// The format to write `image` in when the input came as `input`: the same format when it can
// hold the image, else png (8/16-bit) or pfm (float). A jpeg or other input gives png (or pfm):
// re-encoding a JPEG would lose more, and other formats do not form a stream. Throws eq::Error
// when no
// format can hold the image.
Format output_format(Format input, const cv::Mat& image);

// "8-bit RGB", "16-bit gray+alpha", "32-bit float 4-channel", for messages.
std::string describe_type(const cv::Mat& image);

struct Frame {
  cv::Mat image;
  Format format = Format::png;
  std::string tuple_type;  // PAM's TUPLTYPE when the frame came as PAM, else empty
};

struct Limits {
  // A frame whose header announces more pixels is refused before anything is allocated.
  std::uint64_t max_pixels = std::uint64_t(1) << 28;
  // A frame whose encoded bytes (a PNG's chunks, a JPEG or other whole image) are longer is
  // refused, so that memory stays bounded whatever the input.
  std::uint64_t max_encoded_bytes = std::uint64_t(1) << 30;
};

}  // namespace eq::io
