// PNM (P1-P6), PAM (P7) and PFM: bytes written by hand, round trips checked against
// imgcodecs, maxval scaling, comments, and bad, truncated and oversized headers.
#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <opencv2/imgcodecs.hpp>

#include "eq/error.hpp"
#include "eq/io/netpbm.hpp"
#include "eq/io/pam.hpp"
#include "eq/io/pfm.hpp"
#include "eq/io/pnm.hpp"

#include "io_support.hpp"
#include "test_support.hpp"

namespace eq::io {
namespace {

using iotest::bgr_to_rgb;
using iotest::max_difference;
using iotest::random_image;

ByteSpan netpbm_span(const std::string& bytes) {
  return {reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size()};
}

cv::Mat decode_netpbm_bytes(const std::string& bytes, const Limits& limits = {},
                            std::string* tuple_type = nullptr) {
  cv::Mat image;
  NetpbmHeader header;
  decode_netpbm(netpbm_span(bytes), image, header, limits, "'test'");
  if (tuple_type != nullptr) {
    *tuple_type = header.tuple_type;
  }
  return image;
}

std::string netpbm_message_of(const std::string& bytes, const Limits& limits = {}) {
  return test::error_of([&] { decode_netpbm_bytes(bytes, limits); });
}

using iotest::imdecode;

std::string netpbm_imencode(const char* extension, const cv::Mat& image) {
  std::vector<unsigned char> bytes;
  EXPECT_TRUE(cv::imencode(extension, image, bytes));
  return {bytes.begin(), bytes.end()};
}

std::string floats(std::initializer_list<float> values, bool big_endian) {
  std::string bytes;
  for (float v : values) {
    std::uint32_t bits = std::bit_cast<std::uint32_t>(v);
    for (int i = 0; i < 4; ++i) {
      const int shift = big_endian ? 24 - 8 * i : 8 * i;
      bytes += static_cast<char>(bits >> shift & 0xff);
    }
  }
  return bytes;
}

cv::Mat mat8(int rows, int cols, int channels, std::initializer_list<int> values) {
  cv::Mat image(rows, cols, CV_8UC(channels));
  int i = 0;
  for (int v : values) {
    image.data[i++] = static_cast<unsigned char>(v);
  }
  EXPECT_EQ(static_cast<std::size_t>(i), image.total() * channels);
  return image;
}

TEST(IoNetpbm, ReadsBinaryPgmAndPpmWrittenByHand) {
  EXPECT_EQ(
      max_difference(decode_netpbm_bytes(std::string("P5\n3 2\n255\n\x01\x02\x03\x04\x05\xff", 17)),
                     mat8(2, 3, 1, {1, 2, 3, 4, 5, 255})),
      0);
  // Comments may stand anywhere in the header, also right after a number.
  const std::string ppm =
      std::string("P6 # a comment\n2#w\n 1\n# another\n255\n") + "\x0a\x14\x1e\x28\x32\x3c";
  EXPECT_EQ(max_difference(decode_netpbm_bytes(ppm), mat8(1, 2, 3, {10, 20, 30, 40, 50, 60})), 0);
}

TEST(IoNetpbm, ReadsPlainFormatsAndBitmaps) {
  // PBM: 1 is black. Plain PBM digits need no separation.
  EXPECT_EQ(max_difference(decode_netpbm_bytes("P1\n3 2\n010\n1 1 0\n"),
                           mat8(2, 3, 1, {255, 0, 255, 0, 0, 255})),
            0);
  // Packed PBM rows are padded to whole bytes: 10 pixels take 2 bytes.
  EXPECT_EQ(max_difference(decode_netpbm_bytes(std::string("P4\n10 1\n\xa5\x40", 10)),
                           mat8(1, 10, 1, {0, 255, 0, 255, 255, 0, 255, 0, 255, 0})),
            0);
  EXPECT_EQ(max_difference(decode_netpbm_bytes("P2\n2 2\n255\n0 1 # c\n254\n255"),
                           mat8(2, 2, 1, {0, 1, 254, 255})),
            0);
  EXPECT_EQ(max_difference(decode_netpbm_bytes("P3 1 1 255 7 8 9"), mat8(1, 1, 3, {7, 8, 9})), 0);
  EXPECT_NE(netpbm_message_of("P2 2 1 100 5 101").find("above its maxval 100"), std::string::npos);
}

TEST(IoNetpbm, ScalesSamplesToTheFullRangeOfTheirDepth) {
  // maxval 15: v * 255 / 15 rounded.
  EXPECT_EQ(max_difference(decode_netpbm_bytes(std::string("P5 3 1 15\n\x00\x0f\x07", 13)),
                           mat8(1, 3, 1, {0, 255, 119})),
            0);
  // 16-bit samples are big-endian in the file and host order in memory.
  const cv::Mat wide = decode_netpbm_bytes(std::string("P5 2 1 65535\n\x01\x02\xff\xfe", 17));
  ASSERT_EQ(wide.type(), CV_16UC1);
  EXPECT_EQ(wide.at<std::uint16_t>(0, 0), 0x0102);
  EXPECT_EQ(wide.at<std::uint16_t>(0, 1), 0xfffe);
  // maxval 1023: 1023 -> 65535, 512 -> 32800 (512 * 65535 / 1023 rounded).
  const cv::Mat ten = decode_netpbm_bytes(std::string("P5 2 1 1023\n\x03\xff\x02\x00", 16));
  ASSERT_EQ(ten.type(), CV_16UC1);
  EXPECT_EQ(ten.at<std::uint16_t>(0, 0), 65535);
  EXPECT_EQ(ten.at<std::uint16_t>(0, 1), 32800);
}

TEST(IoNetpbm, PamRgbAlphaKeepsItsChannelOrder) {
  const std::string pam =
      "P7\nWIDTH 2\nHEIGHT 1\nDEPTH 4\nMAXVAL 255\nTUPLTYPE RGB_ALPHA\nENDHDR\n"
      "\x0a\x14\x1e\x28\x32\x3c\x46\x50";
  std::string tuple_type;
  const cv::Mat image = decode_netpbm_bytes(pam, {}, &tuple_type);
  EXPECT_EQ(max_difference(image, mat8(1, 2, 4, {10, 20, 30, 40, 50, 60, 70, 80})), 0);
  EXPECT_EQ(tuple_type, "RGB_ALPHA");
  // And we write exactly those bytes back.
  std::string bytes;
  encode_pam(image, bytes);
  EXPECT_EQ(bytes, pam);
}

TEST(IoNetpbm, PamHeadersWithCommentsAndSeveralTupleTypes) {
  const std::string pam =
      "P7\n# made by hand\nHEIGHT 2\nWIDTH 1\n  DEPTH 2\nMAXVAL 65535\nTUPLTYPE GRAYSCALE\n"
      "TUPLTYPE _ALPHA\nENDHDR\n" +
      std::string("\x01\x00\xff\xff\x00\x02\x00\x00", 8);
  std::string tuple_type;
  const cv::Mat image = decode_netpbm_bytes(pam, {}, &tuple_type);
  ASSERT_EQ(image.type(), CV_16UC2);
  EXPECT_EQ(image.at<cv::Vec2w>(0, 0), cv::Vec2w(256, 65535));
  EXPECT_EQ(image.at<cv::Vec2w>(1, 0), cv::Vec2w(2, 0));
  EXPECT_EQ(tuple_type, "GRAYSCALE _ALPHA");
  // PAM's BLACKANDWHITE has 1 for white (unlike PBM).
  const std::string bitmap =
      "P7\nWIDTH 2\nHEIGHT 1\nDEPTH 1\nMAXVAL 1\nTUPLTYPE BLACKANDWHITE\n"
      "ENDHDR\n" +
      std::string("\x01\x00", 2);
  EXPECT_EQ(max_difference(decode_netpbm_bytes(bitmap), mat8(1, 2, 1, {255, 0})), 0);
}

TEST(IoNetpbm, PfmRowsRunBottomToTopInEitherByteOrder) {
  const bool little = std::endian::native == std::endian::little;
  for (bool big_endian : {false, true}) {
    const std::string pfm = std::string("Pf\n2 2\n") + (big_endian ? "1.0\n" : "-1.0\n") +
                            floats({1.5f, -2.0f, 3.25f, 1e-3f}, big_endian);
    const cv::Mat image = decode_netpbm_bytes(pfm);
    ASSERT_EQ(image.type(), CV_32FC1);
    EXPECT_EQ(image.at<float>(0, 0), 3.25f);  // the file's last row is the image's first
    EXPECT_EQ(image.at<float>(0, 1), 1e-3f);
    EXPECT_EQ(image.at<float>(1, 0), 1.5f);
    EXPECT_EQ(image.at<float>(1, 1), -2.0f);
  }
  // We write the host's byte order and bottom-to-top rows.
  cv::Mat image(2, 1, CV_32FC3);
  image.at<cv::Vec3f>(0, 0) = {1, 2, 3};
  image.at<cv::Vec3f>(1, 0) = {4, 5, 6};
  std::string bytes;
  encode_pfm(image, bytes);
  EXPECT_EQ(bytes, std::string("PF\n1 2\n") + (little ? "-1\n" : "1\n") +
                       floats({4, 5, 6, 1, 2, 3}, !little));
}

TEST(IoNetpbm, RoundTripsEveryFormatDepthAndChannelCount) {
  const cv::Size sizes[] = {{1, 1}, {3, 5}, {5, 3}, {225, 224}, {31, 17}};
  struct Case {
    const char* name;
    void (*encode)(const cv::Mat&, std::string&);
    std::vector<int> types;
  };
  const Case cases[] = {
      {"pnm", encode_pnm, {CV_8UC1, CV_8UC3, CV_16UC1, CV_16UC3}},
      {"pam",
       encode_pam,
       {CV_8UC1, CV_8UC2, CV_8UC3, CV_8UC4, CV_16UC1, CV_16UC2, CV_16UC3, CV_16UC4}},
      {"pfm", encode_pfm, {CV_32FC1, CV_32FC3}},
  };
  for (const auto& c : cases) {
    for (int type : c.types) {
      for (const cv::Size size : sizes) {
        const cv::Mat image = random_image(size.height, size.width, type, type + size.width);
        std::string bytes;
        c.encode(image, bytes);
        SCOPED_TRACE(std::string(c.name) + " type " + std::to_string(type) + " " +
                     std::to_string(size.width) + "x" + std::to_string(size.height));
        EXPECT_EQ(max_difference(decode_netpbm_bytes(bytes), image), 0);
        // imgcodecs, an independent reader, agrees. Its PAM reader (4.6) keeps the file's
        // channel order instead of turning it into BGR, and cannot read 2 or 4 channels
        // (platform-notes.md), so PAM is compared as stored and only for 1 and 3 channels.
        const cv::Mat theirs = imdecode(bytes);
        if (c.name != std::string("pam")) {
          EXPECT_EQ(max_difference(bgr_to_rgb(theirs), image), 0);
        } else if (image.channels() == 1 || image.channels() == 3) {
          EXPECT_EQ(max_difference(theirs, image), 0);
        }
      }
    }
  }
}

TEST(IoNetpbm, ReadsWhatImgcodecsWrites) {
  for (int type : {CV_8UC1, CV_8UC3, CV_16UC1, CV_16UC3}) {
    const cv::Mat bgr = random_image(13, 21, type, 4);
    EXPECT_EQ(max_difference(decode_netpbm_bytes(netpbm_imencode(".pnm", bgr)), bgr_to_rgb(bgr)), 0)
        << type;
  }
  for (int type : {CV_32FC1, CV_32FC3}) {
    const cv::Mat bgr = random_image(13, 21, type, 5);
    EXPECT_EQ(max_difference(decode_netpbm_bytes(netpbm_imencode(".pfm", bgr)), bgr_to_rgb(bgr)), 0)
        << type;
  }
}

TEST(IoNetpbm, WrapperDecodersCheckTheirFormat) {
  cv::Mat image;
  std::string pam;
  encode_pam(random_image(2, 2, CV_8UC3), pam);
  EXPECT_THROW(decode_pnm(netpbm_span(pam), image), Error);
  EXPECT_THROW(decode_pfm(netpbm_span(pam), image), Error);
  EXPECT_NO_THROW(decode_pam(netpbm_span(pam), image));
  std::string pgm;
  encode_pnm(random_image(2, 2, CV_16UC1), pgm);
  EXPECT_EQ(pgm.rfind("P5\n2 2\n65535\n", 0), 0u);
  EXPECT_THROW(decode_pam(netpbm_span(pgm), image), Error);
  EXPECT_NO_THROW(decode_pnm(netpbm_span(pgm), image));
}

TEST(IoNetpbm, BadHeadersAreErrorsNamingTheProblem) {
  struct Case {
    std::string bytes;
    const char* expected;
  };
  const Case cases[] = {
      {"P6\n3 x\n255\n", "'test' has a bad netpbm header: expected its height, found 'x'"},
      {"P6\n0 3\n255\n", "'test' has a bad netpbm header: its width is 0"},
      {"P5\n3 3\n70000\n", "'test' has a bad netpbm header: its maxval 70000 is above 65535"},
      {"P5\n3 3\n0\n", "'test' has a bad netpbm header: its maxval is 0"},
      {"P7\nWIDTH 1\nHEIGHT 1\nDEPTH 5\nMAXVAL 255\nENDHDR\n",
       "'test' has a bad netpbm header: its DEPTH is 5; eq-tools reads 1 to 4 channels"},
      {"P7\nWIDTH 1\nHEIGHT 1\nMAXVAL 255\nENDHDR\n", "'test' has a bad netpbm header: it lacks"},
      {"P7\nWIDTH 1\nCOLOUR red\nENDHDR\n",
       "'test' has a bad netpbm header: unknown PAM header line 'COLOUR red'"},
      {"P7\nWIDTH one\nENDHDR\n", "'test' has a bad netpbm header: bad value in PAM header line"},
      {"Pf\n2 2\nscale\n", "'test' has a bad netpbm header: its scale 'scale' is not a nonzero"},
      {"Pf\n2 2\n0.0\n", "'test' has a bad netpbm header: its scale '0.0' is not a nonzero"},
      {"P6\n99999999999 1\n255\n", "'test' has a bad netpbm header: its width is too large"},
      {"P6\n3 2\n25", "'test' is truncated: it ends inside its netpbm header"},
      {"P6\n3 2\n255\nabc", "'test' is truncated: expected 18 bytes of pixels, got 3"},
      {"P2\n3 2\n255\n1 2 3", "'test' is truncated: expected 6 samples, got 3"},
      {std::string("P4\n9 2\n\x01\x02\x03", 10),
       "'test' is truncated: expected 4 bytes of pixels, got 3"},
      {"PF\n2 1\n-1\n12345678", "'test' is truncated: expected 24 bytes of pixels, got 8"},
  };
  for (const auto& c : cases) {
    const std::string message = netpbm_message_of(c.bytes);
    EXPECT_EQ(message.rfind(c.expected, 0), 0u) << message;
  }
}

TEST(IoNetpbm, HugeHeadersAreRefusedBeforeAllocating) {
  EXPECT_EQ(netpbm_message_of("P6\n100000 100000\n255\n"),
            "'test' announces 100000x100000 pixels (10000000000), more than the limit of "
            "268435456 pixels");
  EXPECT_NE(netpbm_message_of("P7\nWIDTH 70000\nHEIGHT 70000\nDEPTH 4\nMAXVAL 255\nENDHDR\n")
                .find("announces 70000x70000 pixels (4900000000)"),
            std::string::npos);
  EXPECT_NE(netpbm_message_of("PF\n30000 30000\n-1\n").find("announces 30000x30000"),
            std::string::npos);
  EXPECT_NE(netpbm_message_of("P5 4 4 255\n", {15}).find("more than the limit of 15 pixels"),
            std::string::npos);
}

TEST(IoNetpbm, DecodingStopsAtTheEndOfTheImage) {
  std::string first, second;
  encode_pnm(random_image(3, 4, CV_8UC3, 1), first);
  encode_pnm(random_image(3, 4, CV_8UC3, 2), second);
  cv::Mat image;
  NetpbmHeader header;
  EXPECT_EQ(decode_netpbm(netpbm_span(first + second), image, header, {}, "'test'"), first.size());
  EXPECT_EQ(decode_netpbm(netpbm_span("P2 1 1 9 7P2"), image, header, {}, "'test'"), 10u);
}

}  // namespace
}  // namespace eq::io
