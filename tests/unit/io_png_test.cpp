// PNG: round trips, agreement with OpenCV's imgcodecs (an independent decoder and encoder),
// the sample photos, corrupt and truncated data, and the pixel limit.
#include "eq/io/png.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "eq/error.hpp"
#include "test_support.hpp"

#include "io_support.hpp"

namespace eq::io {
namespace {

using iotest::bgr_to_rgb;
using iotest::max_difference;
using iotest::random_image;

ByteSpan png_span(const std::string& bytes) {
  return {reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size()};
}

cv::Mat decode_png_bytes(const std::string& bytes, const Limits& limits = {}) {
  cv::Mat image;
  decode_png(png_span(bytes), image, limits, "'test.png'");
  return image;
}

using iotest::imdecode;

std::string png_imencode(const cv::Mat& bgr) {
  std::vector<unsigned char> bytes;
  EXPECT_TRUE(cv::imencode(".png", bgr, bytes));
  return {bytes.begin(), bytes.end()};
}

// imgcodecs reads gray+alpha as BGRA with the gray repeated: the same image spread that way.
cv::Mat as_imgcodecs_reads(const cv::Mat& image) {
  if (image.channels() != 2) {
    return image;
  }
  std::vector<cv::Mat> planes;
  cv::split(image, planes);
  cv::Mat rgba;
  cv::merge(std::vector<cv::Mat>{planes[0], planes[0], planes[0], planes[1]}, rgba);
  return rgba;
}

std::string png_message_of(const std::string& bytes, const Limits& limits = {}) {
  return test::error_of([&] { decode_png_bytes(bytes, limits); });
}

// The offset of the first chunk of `type` (its length field).
std::size_t find_chunk(const std::string& png, const char* type) {
  std::size_t at = 8;
  while (at + 8 <= png.size()) {
    const auto* p = reinterpret_cast<const unsigned char*>(png.data() + at);
    const std::size_t length = std::size_t(p[0]) << 24 | p[1] << 16 | p[2] << 8 | p[3];
    if (png.compare(at + 4, 4, type) == 0) {
      return at;
    }
    at += length + 12;
  }
  return std::string::npos;
}

void put_be32(std::string& bytes, std::size_t at, std::uint32_t value) {
  for (int i = 0; i < 4; ++i) {
    bytes[at + i] = static_cast<char>(value >> (24 - 8 * i));
  }
}

// Recomputes the CRC of the chunk at `at`, so that a change inside it passes the CRC check.
void fix_crc(std::string& png, std::size_t at) {
  const auto* p = reinterpret_cast<const unsigned char*>(png.data() + at);
  const std::size_t length = std::size_t(p[0]) << 24 | p[1] << 16 | p[2] << 8 | p[3];
  put_be32(png, at + 8 + length, iotest::crc32(p + 4, length + 4));
}

TEST(IoPng, RoundTripsEveryDepthChannelCountAndSize) {
  const cv::Size sizes[] = {{1, 1}, {3, 5}, {5, 3}, {225, 224}, {31, 17}};
  for (int depth : {CV_8U, CV_16U}) {
    for (int channels = 1; channels <= 4; ++channels) {
      for (const cv::Size size : sizes) {
        for (int level : {0, 1, 6}) {
          const cv::Mat image =
              random_image(size.height, size.width, CV_MAKETYPE(depth, channels), channels + level);
          std::string bytes;
          encode_png(image, level, bytes);
          SCOPED_TRACE(std::to_string(size.width) + "x" + std::to_string(size.height) + " " +
                       std::to_string(channels) + " channels, depth " + std::to_string(depth) +
                       ", level " + std::to_string(level));
          EXPECT_EQ(max_difference(decode_png_bytes(bytes), image), 0);
          // imgcodecs, an independent decoder, reads our file as the same pixels.
          EXPECT_EQ(max_difference(bgr_to_rgb(imdecode(bytes)), as_imgcodecs_reads(image)), 0);
        }
      }
    }
  }
}

TEST(IoPng, DecodesWhatImgcodecsEncodes) {
  for (int type : {CV_8UC1, CV_8UC3, CV_8UC4, CV_16UC1, CV_16UC3, CV_16UC4}) {
    const cv::Mat bgr = random_image(37, 41, type, 9);
    EXPECT_EQ(max_difference(decode_png_bytes(png_imencode(bgr)), bgr_to_rgb(bgr)), 0) << type;
  }
}

TEST(IoPng, EncodesNonContinuousImages) {
  const cv::Mat big = random_image(20, 30, CV_8UC3, 2);
  const cv::Mat roi = big(cv::Rect(3, 4, 11, 7));
  ASSERT_FALSE(roi.isContinuous());
  std::string bytes;
  encode_png(roi, 1, bytes);
  EXPECT_EQ(max_difference(decode_png_bytes(bytes), roi), 0);
}

// Every PNG among the sample images (8-bit and 16-bit RGB, RGBA, gray, 1-bit gray, palettes
// with and without transparency, iCCP/sRGB/gAMA chunks) decodes to the pixels cv::imread gives.
TEST(IoPng, SampleImagesMatchImread) {
  if (!test::have_skimage()) {
    GTEST_SKIP() << "python3-skimage's sample images are not installed";
  }
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(test::skimage_data_dir())) {
    if (entry.path().extension() != ".png") {
      continue;
    }
    const std::string path = entry.path().string();
    const cv::Mat expected = bgr_to_rgb(cv::imread(path, cv::IMREAD_UNCHANGED));
    ASSERT_FALSE(expected.empty()) << path;
    const cv::Mat ours = decode_png_bytes(iotest::read_file(path));
    EXPECT_EQ(ours.type(), expected.type()) << path;
    EXPECT_EQ(max_difference(ours, expected), 0) << path;
    ++count;
  }
  EXPECT_GE(count, 20);
  for (const char* name : {"astronaut.png", "chelsea.png", "camera.png", "coffee.png"}) {
    EXPECT_TRUE(std::filesystem::exists(test::skimage_data_dir() + "/" + name)) << name;
  }
}

TEST(IoPng, SixteenBitSamplesAreInHostOrder) {
  if (!test::have_skimage()) {
    GTEST_SKIP() << "python3-skimage's sample images are not installed";
  }
  const std::string bytes = iotest::read_file(test::skimage_data_dir() + "/chessboard_RGB.png");
  const cv::Mat image = decode_png_bytes(bytes);
  ASSERT_EQ(image.type(), CV_16UC3);
  // The first sample as stored in the file (big-endian, after the filter byte of row 0, which
  // is filter type None or Sub and leaves the first pixel as it is) equals ours as a number.
  const cv::Mat expected = bgr_to_rgb(imdecode(bytes));
  EXPECT_EQ(image.at<cv::Vec3w>(0, 0), expected.at<cv::Vec3w>(0, 0));
  EXPECT_EQ(max_difference(image, expected), 0);
}

TEST(IoPng, LevelsTradeSizeForSpeed) {
  if (!test::have_skimage()) {
    GTEST_SKIP() << "python3-skimage's sample images are not installed";
  }
  const cv::Mat photo =
      decode_png_bytes(iotest::read_file(test::skimage_data_dir() + "/camera.png"));
  std::string stored, fast, best;
  encode_png(photo, 0, stored);
  encode_png(photo, 1, fast);
  encode_png(photo, 9, best);
  EXPECT_GT(stored.size(), photo.total());
  // Stored: the rows and their filter bytes, 5 bytes a 64 KiB block, the chunks around them.
  const std::size_t raw = photo.total() * photo.elemSize() + photo.rows;
  EXPECT_LT(stored.size(), raw + 5 * (raw / 65535 + 1) + 64);
  EXPECT_LT(fast.size(), stored.size() * 9 / 10);
  EXPECT_LT(best.size(), fast.size());
  EXPECT_EQ(max_difference(decode_png_bytes(best), photo), 0);
}

TEST(IoPng, AFlippedByteInIdatIsAnError) {
  const std::string good = png_imencode(random_image(16, 16, CV_8UC3, 5));
  const std::size_t idat = find_chunk(good, "IDAT");
  ASSERT_NE(idat, std::string::npos);
  std::string bad = good;
  bad[idat + 8 + 10] = static_cast<char>(bad[idat + 8 + 10] ^ 0x5a);
  // libpng inflates IDAT as it reads it, so zlib's checks may speak before the chunk's CRC.
  EXPECT_EQ(png_message_of(bad).rfind("'test.png' is not a valid PNG: IDAT: ", 0), 0u)
      << png_message_of(bad);
  // With the CRC made to match, zlib's checks (or the row filters) still catch the change.
  fix_crc(bad, idat);
  EXPECT_EQ(png_message_of(bad).rfind("'test.png' is not a valid PNG: IDAT: ", 0), 0u)
      << png_message_of(bad);
  // A flipped byte in the CRC itself.
  std::string bad_crc = good;
  const std::size_t crc_at = find_chunk(good, "IEND") - 1;
  bad_crc[crc_at] = static_cast<char>(bad_crc[crc_at] ^ 1);
  EXPECT_EQ(png_message_of(bad_crc).rfind("'test.png' is not a valid PNG: IDAT: CRC error", 0), 0u)
      << png_message_of(bad_crc);
}

TEST(IoPng, EveryFlippedByteIsAnErrorNotACrash) {
  const std::string good = png_imencode(random_image(3, 5, CV_8UC4, 6));
  for (std::size_t i = 0; i < good.size(); ++i) {
    std::string bad = good;
    bad[i] = static_cast<char>(bad[i] ^ 0x01);
    EXPECT_THROW(decode_png_bytes(bad), Error) << "byte " << i << " of " << good.size();
  }
}

TEST(IoPng, EveryTruncationIsAnError) {
  const std::string good = png_imencode(random_image(5, 3, CV_16UC1, 7));
  for (std::size_t length = 0; length < good.size(); ++length) {
    const std::string message = png_message_of(good.substr(0, length));
    EXPECT_EQ(message.rfind("'test.png' is", 0), 0u) << length << ": " << message;
  }
  EXPECT_EQ(png_message_of(good.substr(0, good.size() - 30)),
            "'test.png' is truncated: the PNG data ends before its IEND chunk");
}

TEST(IoPng, HugeHeadersAreRefusedBeforeAllocating) {
  // A valid IHDR announcing 100000 x 100000 RGBA pixels (40 GB), then nothing.
  std::string png = png_imencode(random_image(1, 1, CV_8UC4));
  const std::size_t ihdr = find_chunk(png, "IHDR");
  put_be32(png, ihdr + 8, 100000);
  put_be32(png, ihdr + 12, 100000);
  fix_crc(png, ihdr);
  EXPECT_EQ(png_message_of(png),
            "'test.png' announces 100000x100000 pixels (10000000000), more than the limit of "
            "268435456 pixels");
  // The limit is inclusive.
  const std::string small = png_imencode(random_image(3, 5, CV_8UC1));
  EXPECT_NE(png_message_of(small, {14}).find("announces 5x3 pixels (15)"), std::string::npos);
  EXPECT_EQ(decode_png_bytes(small, {15}).total(), 15u);
}

}  // namespace
}  // namespace eq::io
