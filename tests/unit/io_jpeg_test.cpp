// JPEG: the sample photos against cv::imread, round trips checked by imgcodecs, CMYK, and bad,
// truncated, doubled and oversized data.
//
// Decoded pixels may differ from imgcodecs's by the IDCT and upsampling of the library build;
// both use Debian's libjpeg-turbo with the default JDCT_ISLOW here, so the tests allow a
// maximum absolute difference of 1 rather than demanding identical bytes.
#include "eq/io/jpeg.hpp"

#include <gtest/gtest.h>

// clang-format off
#include <cstdio>
#include <jpeglib.h>
// clang-format on

#include <cmath>
#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "eq/error.hpp"
#include "eq/io/png.hpp"
#include "test_support.hpp"

#include "io_support.hpp"

namespace eq::io {
namespace {

using iotest::bgr_to_rgb;
using iotest::max_difference;

constexpr double kIdctTolerance = 1;

ByteSpan jpeg_span(const std::string& bytes) {
  return {reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size()};
}

cv::Mat decode_jpeg_bytes(const std::string& bytes, const Limits& limits = {}) {
  cv::Mat image;
  decode_jpeg(jpeg_span(bytes), image, limits, "'test.jpg'");
  return image;
}

std::string jpeg_message_of(const std::string& bytes, const Limits& limits = {}) {
  return test::error_of([&] { decode_jpeg_bytes(bytes, limits); });
}

using iotest::imdecode;

// A smooth test picture (JPEG is meant for those; noise would say little about quality).
cv::Mat smooth_image(int rows, int cols, int channels) {
  cv::Mat image(rows, cols, CV_8UC(channels));
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols; ++x) {
      for (int c = 0; c < channels; ++c) {
        image.ptr(y)[x * channels + c] =
            static_cast<unsigned char>(128 + 100 * std::sin(0.05 * x * (c + 1) + 0.07 * y));
      }
    }
  }
  return image;
}

double psnr(const cv::Mat& a, const cv::Mat& b) {
  return cv::PSNR(a, b);
}

// A CMYK JPEG written with libjpeg directly, independently of the code under test.
std::string cmyk_jpeg(const cv::Mat& cmyk) {
  jpeg_compress_struct info{};
  jpeg_error_mgr errors{};
  info.err = jpeg_std_error(&errors);
  jpeg_create_compress(&info);
  unsigned char* buffer = nullptr;
  unsigned long size = 0;
  jpeg_mem_dest(&info, &buffer, &size);
  info.image_width = static_cast<JDIMENSION>(cmyk.cols);
  info.image_height = static_cast<JDIMENSION>(cmyk.rows);
  info.input_components = 4;
  info.in_color_space = JCS_CMYK;
  jpeg_set_defaults(&info);
  jpeg_set_quality(&info, 90, TRUE);
  jpeg_start_compress(&info, TRUE);
  for (int y = 0; y < cmyk.rows; ++y) {
    JSAMPROW row = const_cast<unsigned char*>(cmyk.ptr(y));
    jpeg_write_scanlines(&info, &row, 1);
  }
  jpeg_finish_compress(&info);
  jpeg_destroy_compress(&info);
  std::string bytes(reinterpret_cast<const char*>(buffer), size);
  std::free(buffer);
  return bytes;
}

TEST(IoJpeg, SamplePhotosMatchImreadWithinTheIdct) {
  if (!test::have_skimage()) {
    GTEST_SKIP() << "python3-skimage's sample images are not installed";
  }
  for (const char* name : {"hubble_deep_field.jpg", "rocket.jpg", "retina.jpg"}) {
    const std::string path = test::skimage_data_dir() + "/" + name;
    const cv::Mat expected = bgr_to_rgb(cv::imread(path, cv::IMREAD_UNCHANGED));
    ASSERT_FALSE(expected.empty()) << path;
    const cv::Mat ours = decode_jpeg_bytes(iotest::read_file(path));
    EXPECT_EQ(ours.type(), CV_8UC3) << name;
    EXPECT_LE(max_difference(ours, expected), kIdctTolerance) << name;
  }
}

TEST(IoJpeg, RoundTripsGrayAndRgb) {
  const cv::Size sizes[] = {{1, 1}, {3, 5}, {225, 224}, {17, 33}};
  for (int channels : {1, 3}) {
    for (const cv::Size size : sizes) {
      const cv::Mat image = smooth_image(size.height, size.width, channels);
      std::string bytes;
      encode_jpeg(image, 95, bytes);
      const cv::Mat ours = decode_jpeg_bytes(bytes);
      SCOPED_TRACE(std::to_string(size.width) + "x" + std::to_string(size.height) + "x" +
                   std::to_string(channels));
      ASSERT_EQ(ours.type(), image.type());
      // imgcodecs reads our file as we do, and the picture survives quality 95.
      EXPECT_LE(max_difference(ours, bgr_to_rgb(imdecode(bytes))), kIdctTolerance);
      if (image.total() > 100) {
        EXPECT_GT(psnr(ours, image), 35);
      }
    }
  }
}

TEST(IoJpeg, QualityChangesTheSize) {
  const cv::Mat image = smooth_image(64, 64, 3);
  std::string high, low;
  encode_jpeg(image, 95, high);
  encode_jpeg(image, 30, low);
  EXPECT_LT(low.size(), high.size());
  EXPECT_GT(psnr(decode_jpeg_bytes(high), image), psnr(decode_jpeg_bytes(low), image));
}

TEST(IoJpeg, ChannelOrderIsRgb) {
  cv::Mat red(16, 16, CV_8UC3, cv::Scalar(250, 10, 10));  // R, G, B in file order
  std::string bytes;
  encode_jpeg(red, 95, bytes);
  const cv::Vec3b pixel = decode_jpeg_bytes(bytes).at<cv::Vec3b>(8, 8);
  EXPECT_GT(pixel[0], 200);
  EXPECT_LT(pixel[2], 60);
  // imgcodecs reads the same file as BGR: red is its last channel.
  EXPECT_GT(imdecode(bytes).at<cv::Vec3b>(8, 8)[2], 200);
}

TEST(IoJpeg, CmykBecomesRgbAsImgcodecsDoesIt) {
  const cv::Mat cmyk = iotest::random_image(24, 40, CV_8UC4, 3);
  cv::Mat smooth;
  cv::GaussianBlur(cmyk, smooth, cv::Size(9, 9), 3);
  const std::string bytes = cmyk_jpeg(smooth);
  const cv::Mat ours = decode_jpeg_bytes(bytes);
  ASSERT_EQ(ours.type(), CV_8UC3);
  EXPECT_LE(max_difference(ours, bgr_to_rgb(imdecode(bytes))), kIdctTolerance);
}

TEST(IoJpeg, TruncatedDataIsAnError) {
  std::string bytes;
  encode_jpeg(smooth_image(64, 64, 3), 90, bytes);
  for (std::size_t length :
       {std::size_t(0), std::size_t(2), std::size_t(100), bytes.size() / 2, bytes.size() - 2}) {
    EXPECT_THROW(decode_jpeg_bytes(bytes.substr(0, length)), Error) << length;
  }
  EXPECT_EQ(jpeg_message_of(bytes.substr(0, bytes.size() / 2)),
            "'test.jpg' is truncated: the JPEG data ends before the image does");
  if (test::have_skimage()) {
    const std::string path = test::skimage_data_dir() + "/truncated.jpg";
    EXPECT_NE(jpeg_message_of(iotest::read_file(path)).find("is truncated"), std::string::npos);
  }
}

TEST(IoJpeg, GarbageIsAnErrorNotACrash) {
  std::string bytes;
  encode_jpeg(smooth_image(32, 32, 3), 90, bytes);
  for (std::size_t i = 0; i < bytes.size(); i += 7) {
    std::string bad = bytes;
    bad[i] = static_cast<char>(bad[i] ^ 0xff);
    try {
      decode_jpeg_bytes(bad);  // a flipped byte in the entropy-coded data may well decode
    } catch (const Error&) {
    }
  }
  EXPECT_EQ(jpeg_message_of("\xff\xd8\xff\xe0 not really").rfind("'test.jpg' is", 0), 0u);
}

TEST(IoJpeg, TwoJpegsInARowAreAnError) {
  std::string bytes;
  encode_jpeg(smooth_image(8, 8, 1), 90, bytes);
  EXPECT_NE(jpeg_message_of(bytes + bytes).find("holds more than one JPEG image"),
            std::string::npos);
}

TEST(IoJpeg, HugeHeadersAreRefusedBeforeAllocating) {
  std::string bytes;
  encode_jpeg(smooth_image(8, 8, 3), 90, bytes);
  const std::size_t sof = bytes.find("\xff\xc0");
  ASSERT_NE(sof, std::string::npos);
  // SOF0: marker, length (2), precision (1), height (2), width (2).
  bytes[sof + 5] = static_cast<char>(0xea);
  bytes[sof + 6] = static_cast<char>(0x60);  // 60000
  bytes[sof + 7] = static_cast<char>(0xea);
  bytes[sof + 8] = static_cast<char>(0x60);
  EXPECT_EQ(jpeg_message_of(bytes),
            "'test.jpg' announces 60000x60000 pixels (3600000000), more than the limit of "
            "268435456 pixels");
}

TEST(IoJpeg, EncodingRefusesWhatJpegCannotHold) {
  std::string bytes;
  EXPECT_THROW(encode_jpeg(cv::Mat(4, 4, CV_16UC3, cv::Scalar::all(0)), 95, bytes), Error);
  EXPECT_THROW(encode_jpeg(cv::Mat(4, 4, CV_8UC4, cv::Scalar::all(0)), 95, bytes), Error);
  EXPECT_THROW(encode_jpeg(cv::Mat(4, 4, CV_8UC2, cv::Scalar::all(0)), 95, bytes), Error);
}

}  // namespace
}  // namespace eq::io
