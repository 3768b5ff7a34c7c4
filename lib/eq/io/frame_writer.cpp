#include "eq/io/frame_writer.hpp"

#include <cerrno>
#include <cstring>

#include "eq/error.hpp"
#include "eq/io/atomic_file.hpp"
#include "eq/io/jpeg.hpp"
#include "eq/io/pam.hpp"
#include "eq/io/pfm.hpp"
#include "eq/io/png.hpp"
#include "eq/io/pnm.hpp"

namespace eq::io {

void encode(const cv::Mat& image, const WriteOptions& options, std::string& out) {
  check_can_hold(options.format, image);
  switch (options.format) {
    case Format::png:
      encode_png(image, options.png_level, out);
      return;
    case Format::jpeg:
      encode_jpeg(image, options.jpeg_quality, out);
      return;
    case Format::pnm:
      encode_pnm(image, out);
      return;
    case Format::pam:
      encode_pam(image, out);
      return;
    case Format::pfm:
      encode_pfm(image, out);
      return;
    case Format::other:
      break;
  }
  throw Error("cannot write images in format " + quote(to_string(options.format)));
}

std::string encode(const cv::Mat& image, const WriteOptions& options) {
  std::string out;
  encode(image, options, out);
  return out;
}

FrameWriter::FrameWriter(std::FILE* out, std::string name) : m_out(out), m_name(std::move(name)) {}

void FrameWriter::write(const cv::Mat& image, const WriteOptions& options) {
  encode(image, options, m_buffer);
  write_encoded(m_buffer);
}

void FrameWriter::write_encoded(std::string_view bytes) {
  errno = 0;
  if (std::fwrite(bytes.data(), 1, bytes.size(), m_out) != bytes.size() ||
      std::fflush(m_out) != 0) {
    throw Error("writing frame " + std::to_string(m_frames + 1) + " to " + m_name +
                " failed: " + std::strerror(errno != 0 ? errno : EIO));
  }
  ++m_frames;
}

void write_image_file(const std::string& path, const cv::Mat& image, const WriteOptions& options) {
  const std::string bytes = encode(image, options);
  if (path == "-") {
    FrameWriter(stdout).write_encoded(bytes);
    return;
  }
  AtomicFile file(path);
  file.write(bytes);
  file.commit();
}

}  // namespace eq::io
