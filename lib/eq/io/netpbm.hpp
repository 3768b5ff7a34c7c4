#pragma once
// The netpbm family, PBM/PGM/PPM (P1-P6), PAM (P7) and PFM (Pf, PF), read by one parser that
// works on memory (MemorySource) and on streams (ByteInput) alike.
//
// P1-P6: the magic, then decimal width, height and (except for PBM) maxval separated by
// whitespace, where '#' starts a comment that runs to the end of the line; one whitespace byte
// ends the header and the raster follows. PBM's 1 is black: it reads as 0, and 0 as 255.
// PAM: "P7", then lines "WIDTH n", "HEIGHT n", "DEPTH n", "MAXVAL n", "TUPLTYPE text"
// (repeatable, joined with spaces), comments, and "ENDHDR"; DEPTH 1 to 4 is read.
// PFM: "PF" (RGB) or "Pf" (gray), width, height and a scale whose sign gives the byte order of
// the 32-bit floats (negative: little-endian); the file's rows run bottom to top, the image's
// top to bottom. Samples are read as stored; the scale's magnitude is not applied.
// Integer samples with maxval other than 255 or 65535 are scaled to the depth's full range
// (frame.hpp); samples above maxval are clamped in binary rasters and refused in plain ones.
//
// The reader never consumes bytes past its image: after the header exactly the raster's bytes
// (binary formats) or up to the last digit of the last sample (plain formats P1-P3), so frames
// can follow each other in a stream.

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>

#include "eq/io/bytes.hpp"
#include "eq/io/frame.hpp"

namespace eq::io {

struct NetpbmHeader {
  char magic = 0;  // '1'..'7', 'f' or 'F'
  int width = 0;
  int height = 0;
  int channels = 0;
  int maxval = 0;              // 1..65535 (1 for PBM); 0 for PFM
  bool little_endian = false;  // PFM's byte order
  std::string tuple_type;      // PAM's TUPLTYPE

  Format format() const;
  bool plain() const { return magic >= '1' && magic <= '3'; }
  // The OpenCV type of the decoded image: CV_8U for maxval < 256, CV_16U above, CV_32F for PFM.
  int type() const;
  // The size of the raster in the file, for the binary formats (P4-P7, PFM).
  std::uint64_t raster_bytes() const;
};

// Reads one netpbm image from `source` (a MemorySource or a ByteInput) into `out`, leaving the
// source just past it, and fills `header`. The header's size is checked against `limits` before
// any pixel memory is allocated. Throws eq::Error naming `what` for a bad or truncated image.
template <class Source>
void read_netpbm(Source& source, cv::Mat& out, NetpbmHeader& header, const Limits& limits,
                 const std::string& what);

// Decodes the netpbm image at the start of `bytes`; returns how many bytes it used.
std::size_t decode_netpbm(ByteSpan bytes, cv::Mat& out, NetpbmHeader& header, const Limits& limits,
                          const std::string& what);

// Appends `header` and the rows of an 8- or 16-bit `image` as netpbm stores them (16-bit
// big-endian), replacing the content of `out`.
void write_netpbm(const std::string& header, const cv::Mat& image, std::string& out);

}  // namespace eq::io
