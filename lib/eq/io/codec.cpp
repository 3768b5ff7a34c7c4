#include "eq/io/codec.hpp"

#include <climits>
#include <cstring>

#include "eq/error.hpp"

namespace eq::io {
namespace {

bool is_magic_space(unsigned char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

bool starts_with(ByteSpan bytes, const char* magic, std::size_t length) {
  return bytes.size() >= length && std::memcmp(bytes.data(), magic, length) == 0;
}

void probe_tiff(ByteSpan b, ForeignHeader& header) {
  const bool little = b[0] == 'I';
  const auto u16 = [&](std::size_t at) { return little ? load_le16(&b[at]) : load_be16(&b[at]); };
  const auto u32 = [&](std::size_t at) { return little ? load_le32(&b[at]) : load_be32(&b[at]); };
  if (b.size() < 8) {
    return;
  }
  const std::uint64_t ifd = u32(4);
  if (ifd + 2 > b.size()) {
    return;
  }
  const unsigned entries = u16(ifd);
  for (unsigned i = 0; i < entries; ++i) {
    const std::uint64_t at = ifd + 2 + 12 * std::uint64_t(i);
    if (at + 12 > b.size()) {
      return;
    }
    const unsigned tag = u16(at);
    const unsigned type = u16(at + 2);
    if (tag != 256 && tag != 257) {
      continue;
    }
    std::uint64_t value = type == 3 ? u16(at + 8) : type == 4 ? u32(at + 8) : 0;
    if (type != 3 && type != 4) {
      continue;
    }
    (tag == 256 ? header.width : header.height) = value;
  }
}

void probe_bmp(ByteSpan b, ForeignHeader& header) {
  if (b.size() < 26) {
    return;
  }
  if (load_le32(&b[14]) == 12) {
    header.width = load_le16(&b[18]);
    header.height = load_le16(&b[20]);
    return;
  }
  const auto w = static_cast<std::int32_t>(load_le32(&b[18]));
  const auto h = static_cast<std::int32_t>(load_le32(&b[22]));
  header.width = static_cast<std::uint64_t>(w < 0 ? -std::int64_t(w) : w);
  header.height = static_cast<std::uint64_t>(h < 0 ? -std::int64_t(h) : h);
}

void probe_webp(ByteSpan b, ForeignHeader& header) {
  if (b.size() < 30) {
    return;
  }
  if (std::memcmp(&b[12], "VP8X", 4) == 0) {
    header.width = 1 + (load_le32(&b[24]) & 0xffffff);
    header.height = 1 + (load_le32(&b[27]) & 0xffffff);
  } else if (std::memcmp(&b[12], "VP8L", 4) == 0 && b[20] == 0x2f) {
    const std::uint32_t bits = load_le32(&b[21]);
    header.width = 1 + (bits & 0x3fff);
    header.height = 1 + (bits >> 14 & 0x3fff);
  } else if (std::memcmp(&b[12], "VP8 ", 4) == 0 && b[23] == 0x9d && b[24] == 0x01 &&
             b[25] == 0x2a) {
    header.width = load_le16(&b[26]) & 0x3fff;
    header.height = load_le16(&b[28]) & 0x3fff;
  }
}

}  // namespace

Format sniff_format(ByteSpan b) {
  if (starts_with(b, "\x89PNG\r\n\x1a\n", 8)) {
    return Format::png;
  }
  if (b.size() >= 3 && b[0] == 0xff && b[1] == 0xd8 && b[2] == 0xff) {
    return Format::jpeg;
  }
  if (b.size() >= 3 && b[0] == 'P' && is_magic_space(b[2])) {
    if (b[1] >= '1' && b[1] <= '6') {
      return Format::pnm;
    }
    if (b[1] == '7') {
      return Format::pam;
    }
    if (b[1] == 'f' || b[1] == 'F') {
      return Format::pfm;
    }
  }
  return Format::other;
}

ForeignHeader probe_foreign(ByteSpan b) {
  ForeignHeader header;
  if (starts_with(b, "II*\0", 4) || starts_with(b, "MM\0*", 4)) {
    header.kind = "TIFF";
    probe_tiff(b, header);
  } else if (starts_with(b, "BM", 2)) {
    header.kind = "BMP";
    probe_bmp(b, header);
  } else if (starts_with(b, "RIFF", 4) && b.size() >= 12 && std::memcmp(&b[8], "WEBP", 4) == 0) {
    header.kind = "WebP";
    probe_webp(b, header);
  } else if (starts_with(b, "v/1\x01", 4)) {
    header.kind = "OpenEXR";
  } else if (starts_with(b, "#?RADIANCE", 10) || starts_with(b, "#?RGBE", 6)) {
    header.kind = "Radiance HDR";
  } else if (starts_with(b, "\x59\xa6\x6a\x95", 4)) {
    header.kind = "Sun raster";
  } else if (starts_with(b, "\x00\x00\x00\x0cjP  ", 8) || starts_with(b, "\xff\x4f\xff\x51", 4)) {
    header.kind = "JPEG 2000";
  } else if (starts_with(b, "GIF87a", 6) || starts_with(b, "GIF89a", 6)) {
    header.kind = "GIF";
  }
  return header;
}

void check_pixel_limit(std::uint64_t width, std::uint64_t height, const Limits& limits,
                       const std::string& what) {
  const bool overflows = height != 0 && width > UINT64_MAX / height;
  if (!overflows && width * height <= limits.max_pixels) {
    return;
  }
  const std::string count = overflows ? "more than 2^64" : std::to_string(width * height);
  throw Error(what + " announces " + std::to_string(width) + "x" + std::to_string(height) +
              " pixels (" + count + "), more than the limit of " +
              std::to_string(limits.max_pixels) + " pixels");
}

void prepare_image(cv::Mat& out, int rows, int cols, int type) {
  if ((out.u != nullptr && out.u->refcount > 1) || !out.isContinuous()) {
    out.release();
  }
  out.create(rows, cols, type);
}

void check_frame_type(const cv::Mat& image, const std::string& what) {
  const int depth = image.depth();
  if ((depth == CV_8U || depth == CV_16U || depth == CV_32F) && image.channels() >= 1 &&
      image.channels() <= 4) {
    return;
  }
  throw Error(what + " is a " + describe_type(image) +
              " image; eq-tools handles 8-bit, 16-bit and 32-bit float images of 1 to 4 channels");
}

}  // namespace eq::io
