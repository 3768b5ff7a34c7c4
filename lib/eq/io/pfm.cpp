#include "eq/io/pfm.hpp"

#include <bit>
#include <cstring>

#include "eq/error.hpp"
#include "eq/io/codec.hpp"
#include "eq/io/netpbm.hpp"

namespace eq::io {

void decode_pfm(ByteSpan bytes, cv::Mat& out, const Limits& limits, const std::string& what) {
  if (sniff_format(bytes) != Format::pfm) {
    throw Error(what + " is not a PFM image");
  }
  NetpbmHeader header;
  decode_netpbm(bytes, out, header, limits, what);
}

void encode_pfm(const cv::Mat& image, std::string& out) {
  check_can_hold(Format::pfm, image);
  const bool little = std::endian::native == std::endian::little;
  const std::string header = std::string(image.channels() == 1 ? "Pf\n" : "PF\n") +
                             std::to_string(image.cols) + " " + std::to_string(image.rows) +
                             (little ? "\n-1\n" : "\n1\n");
  const std::size_t row_bytes = image.cols * image.elemSize();
  out.clear();
  out.reserve(header.size() + row_bytes * image.rows);
  out += header;
  const std::size_t start = out.size();
  out.resize(start + row_bytes * image.rows);
  char* target = out.data() + start;
  for (int y = image.rows - 1; y >= 0; --y, target += row_bytes) {
    std::memcpy(target, image.ptr(y), row_bytes);
  }
}

}  // namespace eq::io
