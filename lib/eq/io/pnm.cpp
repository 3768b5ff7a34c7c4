#include "eq/io/pnm.hpp"

#include "eq/error.hpp"
#include "eq/io/codec.hpp"
#include "eq/io/netpbm.hpp"

namespace eq::io {

void decode_pnm(ByteSpan bytes, cv::Mat& out, const Limits& limits, const std::string& what) {
  if (sniff_format(bytes) != Format::pnm) {
    throw Error(what + " is not a PBM, PGM or PPM image (P1-P6)");
  }
  NetpbmHeader header;
  decode_netpbm(bytes, out, header, limits, what);
}

void encode_pnm(const cv::Mat& image, std::string& out) {
  check_can_hold(Format::pnm, image);
  const std::string header = std::string(image.channels() == 1 ? "P5\n" : "P6\n") +
                             std::to_string(image.cols) + " " + std::to_string(image.rows) +
                             (image.depth() == CV_16U ? "\n65535\n" : "\n255\n");
  write_netpbm(header, image, out);
}

}  // namespace eq::io
