// PNG decoding of every filter type, depth, channel count and odd size, on files written by
// libpng itself with one filter forced (an encoder independent of eq-tools' own), in one IDAT
// chunk and in many; and files outside the common case (tRNS, interlaced, extra data after the
// zlib stream) decoding as they did before the libdeflate path.
#include <gtest/gtest.h>
#include <png.h>

#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "eq/error.hpp"
#include "eq/io/png.hpp"
#include "test_support.hpp"

#include "io_support.hpp"

namespace eq::io {
namespace {

using iotest::max_difference;
using iotest::random_image;

struct WriteSpec {
  int filter = PNG_FILTER_NONE;   // the one filter libpng may use
  std::size_t idat_bytes = 8192;  // libpng's compression buffer: the size of each IDAT chunk
  bool interlaced = false;
  bool trns = false;  // a tRNS chunk (gray and RGB images)
};

void append(png_structp png, png_bytep data, std::size_t count) {
  static_cast<std::string*>(png_get_io_ptr(png))->append(reinterpret_cast<char*>(data), count);
}

// `image` (8- or 16-bit, 1 to 4 channels, host byte order) as libpng writes it under `spec`.
std::string libpng_encode(const cv::Mat& image, const WriteSpec& spec) {
  static constexpr int kTypes[] = {PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA,
                                   PNG_COLOR_TYPE_RGB, PNG_COLOR_TYPE_RGB_ALPHA};
  std::string out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    ADD_FAILURE() << "libpng could not write the test image";
    return "";
  }
  png_set_write_fn(png, &out, append, nullptr);
  const int bits = image.depth() == CV_16U ? 16 : 8;
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.cols),
               static_cast<png_uint_32>(image.rows), bits, kTypes[image.channels() - 1],
               spec.interlaced ? PNG_INTERLACE_ADAM7 : PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, spec.filter);
  png_set_compression_buffer_size(png, spec.idat_bytes);
  png_color_16 transparent{};
  if (spec.trns) {
    png_set_tRNS(png, info, nullptr, 0, &transparent);
  }
  png_write_info(png, info);
  if (bits == 16) {
    png_set_swap(png);
  }
  std::vector<png_bytep> rows(static_cast<std::size_t>(image.rows));
  for (int y = 0; y < image.rows; ++y) {
    rows[static_cast<std::size_t>(y)] = const_cast<png_bytep>(image.ptr(y));
  }
  png_write_image(png, rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

cv::Mat decode_filtered_png(const std::string& bytes) {
  cv::Mat image;
  decode_png({reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size()}, image, {},
             "'test.png'");
  return image;
}

int idat_count(const std::string& png) {
  int count = 0;
  for (std::size_t at = 8; at + 8 <= png.size();) {
    const auto* p = reinterpret_cast<const unsigned char*>(png.data() + at);
    const std::size_t length = std::size_t(p[0]) << 24 | p[1] << 16 | p[2] << 8 | p[3];
    count += png.compare(at + 4, 4, "IDAT") == 0;
    at += length + 12;
  }
  return count;
}

TEST(IoPngFilters, EveryFilterDepthChannelCountAndSizeDecodes) {
  const cv::Size sizes[] = {{1, 1}, {3, 5}, {5, 3}, {225, 224}, {320, 160}};
  const int filters[] = {PNG_FILTER_NONE, PNG_FILTER_SUB,   PNG_FILTER_UP,
                         PNG_FILTER_AVG,  PNG_FILTER_PAETH, PNG_ALL_FILTERS};
  for (const int depth : {CV_8U, CV_16U}) {
    for (int channels = 1; channels <= 4; ++channels) {
      for (const cv::Size size : sizes) {
        for (const int filter : filters) {
          // Smooth content, so that Up, Average and Paeth predict something.
          cv::Mat image = random_image(size.height, size.width, CV_MAKETYPE(depth, channels),
                                       channels * 7 + filter);
          cv::blur(image, image, {3, 3});
          for (const std::size_t idat : {std::size_t{8192}, std::size_t{1} << 20}) {
            const std::string bytes = libpng_encode(image, {filter, idat});
            SCOPED_TRACE(std::to_string(size.width) + "x" + std::to_string(size.height) + ", " +
                         std::to_string(channels) + " channels, depth " + std::to_string(depth) +
                         ", filter " + std::to_string(filter) + ", " +
                         std::to_string(idat_count(bytes)) + " IDAT chunks");
            EXPECT_EQ(max_difference(decode_filtered_png(bytes), image), 0);
          }
        }
      }
    }
  }
}

TEST(IoPngFilters, ThePhotosDecodeAsImgcodecsReadsThemWithEveryFilter) {
  if (!eq::test::have_skimage()) {
    GTEST_SKIP() << "python3-skimage's sample images are not installed";
  }
  for (const auto& name : eq::test::photo_names()) {
    const cv::Mat& rgb = eq::test::photo(name);
    for (const int filter : {PNG_FILTER_UP, PNG_FILTER_AVG, PNG_FILTER_PAETH, PNG_ALL_FILTERS}) {
      const std::string bytes = libpng_encode(rgb, {filter});
      cv::Mat bgr = cv::imdecode(std::vector<unsigned char>(bytes.begin(), bytes.end()),
                                 cv::IMREAD_UNCHANGED);
      EXPECT_EQ(max_difference(decode_filtered_png(bytes), iotest::bgr_to_rgb(bgr)), 0)
          << name << " " << filter;
    }
  }
}

TEST(IoPngFilters, TransparencyAndInterlacingStillDecode) {
  cv::Mat rgb = random_image(9, 11, CV_8UC3, 5);
  rgb.at<cv::Vec3b>(2, 3) = cv::Vec3b(0, 0, 0);  // the transparent colour
  const cv::Mat with_alpha =
      decode_filtered_png(libpng_encode(rgb, {PNG_FILTER_NONE, 8192, false, true}));
  ASSERT_EQ(with_alpha.channels(), 4);
  EXPECT_EQ(with_alpha.at<cv::Vec4b>(2, 3)[3], 0);
  EXPECT_EQ(with_alpha.at<cv::Vec4b>(0, 0)[3], 255);
  const cv::Mat interlaced =
      decode_filtered_png(libpng_encode(rgb, {PNG_FILTER_PAETH, 8192, true}));
  EXPECT_EQ(max_difference(interlaced, rgb), 0);
}

TEST(IoPngFilters, DataAfterTheZlibStreamIsAnError) {
  const cv::Mat grey = random_image(6, 7, CV_8UC1, 3);
  std::string bytes = libpng_encode(grey, {PNG_FILTER_SUB, 1 << 20});
  // One IDAT chunk: append two bytes to its data, fixing its length and CRC.
  const std::size_t at = bytes.find("IDAT") - 4;
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data() + at);
  const std::uint32_t length = std::uint32_t(p[0]) << 24 | p[1] << 16 | p[2] << 8 | p[3];
  bytes.insert(at + 8 + length, "\x01\x02", 2);
  const std::uint32_t grown = length + 2;
  for (int i = 0; i < 4; ++i) {
    bytes[at + static_cast<std::size_t>(i)] = static_cast<char>(grown >> (24 - 8 * i));
  }
  const std::uint32_t crc =
      iotest::crc32(reinterpret_cast<const unsigned char*>(bytes.data() + at + 4), grown + 4);
  for (int i = 0; i < 4; ++i) {
    bytes[at + 8 + grown + static_cast<std::size_t>(i)] = static_cast<char>(crc >> (24 - 8 * i));
  }
  const std::string message = eq::test::error_of([&] { decode_filtered_png(bytes); });
  EXPECT_EQ(message.rfind("'test.png' is not a valid PNG: ", 0), 0u) << message;
}

}  // namespace
}  // namespace eq::io
