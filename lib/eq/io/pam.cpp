#include "eq/io/pam.hpp"

#include "eq/error.hpp"
#include "eq/io/codec.hpp"
#include "eq/io/netpbm.hpp"

namespace eq::io {

const char* pam_tuple_type(int channels) {
  static constexpr const char* kTypes[] = {"GRAYSCALE", "GRAYSCALE_ALPHA", "RGB", "RGB_ALPHA"};
  return channels >= 1 && channels <= 4 ? kTypes[channels - 1] : "";
}

void decode_pam(ByteSpan bytes, cv::Mat& out, std::string* tuple_type, const Limits& limits,
                const std::string& what) {
  if (sniff_format(bytes) != Format::pam) {
    throw Error(what + " is not a PAM image (P7)");
  }
  NetpbmHeader header;
  decode_netpbm(bytes, out, header, limits, what);
  if (tuple_type != nullptr) {
    *tuple_type = header.tuple_type;
  }
}

void encode_pam(const cv::Mat& image, std::string& out) {
  check_can_hold(Format::pam, image);
  const std::string header = "P7\nWIDTH " + std::to_string(image.cols) + "\nHEIGHT " +
                             std::to_string(image.rows) + "\nDEPTH " +
                             std::to_string(image.channels()) + "\nMAXVAL " +
                             (image.depth() == CV_16U ? "65535" : "255") + "\nTUPLTYPE " +
                             pam_tuple_type(image.channels()) + "\nENDHDR\n";
  write_netpbm(header, image, out);
}

}  // namespace eq::io
