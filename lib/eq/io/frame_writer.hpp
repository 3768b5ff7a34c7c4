#pragma once
// Writing frames: encoding, frame streams and image files (conventions section 6).
//
// encode() turns an image into the bytes of one file in a format; it throws eq::Error when the
// format cannot hold the image (frame.hpp, can_hold) rather than converting it. A FrameWriter
// writes whole encoded frames to a stdio stream, one fwrite per frame followed by a flush, so
// that a reader at the other end of a pipe gets each frame as soon as it is made, and a failed
// write is an error, never a silently short stream. write_image_file() writes one image
// atomically: the file appears complete or not at all.

#include <cstdio>
#include <opencv2/core.hpp>
#include <string>
#include <string_view>

#include "eq/io/frame.hpp"

namespace eq::io {

struct WriteOptions {
  Format format = Format::png;
  int jpeg_quality = 95;  // 1..100
  int png_level = 1;      // 0..9; 1 is OpenCV's fast default setting (png.hpp)
};

// The bytes of `image` as one file of `options.format`. Throws eq::Error when the format cannot
// hold the image, naming the formats that can.
std::string encode(const cv::Mat& image, const WriteOptions& options = {});
// The same into `out`, replacing its content and reusing its memory.
void encode(const cv::Mat& image, const WriteOptions& options, std::string& out);

class FrameWriter {
 public:
  // Writes to `out` (not closed by the writer); `name` is used in messages.
  explicit FrameWriter(std::FILE* out = stdout, std::string name = "standard output");

  // Encodes and writes one frame; encoding and write failures are an eq::Error. Every format
  // but `other` is self-delimiting, so frames of any mix of formats form a stream.
  void write(const cv::Mat& image, const WriteOptions& options = {});
  // Writes bytes that are already one encoded frame (of any format: the bytes say which).
  void write_encoded(std::string_view bytes);
  int frames_written() const { return m_frames; }

 private:
  std::FILE* m_out;
  std::string m_name;
  std::string m_buffer;
  int m_frames = 0;
};

// Writes `image` as `options.format` to `path` through an AtomicFile (to standard output for
// "-"). The format is the options' whatever the extension; format_for_path() picks one from it.
void write_image_file(const std::string& path, const cv::Mat& image,
                      const WriteOptions& options = {});

}  // namespace eq::io
