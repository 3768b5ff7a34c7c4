// The helpers declared in io_support.hpp.
#include "io_support.hpp"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <vector>

namespace eq::iotest {
namespace {

// Removes the folders made by temp_dir() when the test program ends.
struct Folders {
  std::vector<std::string> paths;
  ~Folders() {
    for (const auto& path : paths) {
      std::error_code error;
      std::filesystem::remove_all(path, error);
    }
  }
};

Folders& folders() {
  static Folders all;
  return all;
}

}  // namespace

cv::Mat random_image(int rows, int cols, int type, unsigned seed) {
  cv::Mat image(rows, cols, type);
  cv::RNG rng(seed * 7919u + 17u);
  switch (CV_MAT_DEPTH(type)) {
    case CV_8U:
      rng.fill(image, cv::RNG::UNIFORM, 0, 256);
      break;
    case CV_16U:
      rng.fill(image, cv::RNG::UNIFORM, 0, 65536);
      break;
    default:
      rng.fill(image, cv::RNG::UNIFORM, -2.0, 2.0);
      break;
  }
  return image;
}

double max_difference(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) {
    return std::numeric_limits<double>::infinity();
  }
  if (a.empty()) {
    return 0;
  }
  return cv::norm(a, b, cv::NORM_INF);
}

cv::Mat bgr_to_rgb(const cv::Mat& image) {
  cv::Mat out;
  if (image.channels() == 3) {
    cv::cvtColor(image, out, cv::COLOR_BGR2RGB);
  } else if (image.channels() == 4) {
    cv::cvtColor(image, out, cv::COLOR_BGRA2RGBA);
  } else {
    out = image.clone();
  }
  return out;
}

std::string temp_dir() {
  std::string pattern = ::testing::TempDir() + "eq_io_test.XXXXXX";
  if (::mkdtemp(pattern.data()) == nullptr) {
    throw std::runtime_error("mkdtemp failed");
  }
  folders().paths.push_back(pattern);
  return pattern;
}

void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) {
    throw std::runtime_error("cannot write " + path);
  }
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw std::runtime_error("cannot read " + path);
  }
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

cv::Mat imdecode(const std::string& bytes) {
  const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8U, const_cast<char*>(bytes.data()));
  return cv::imdecode(buffer, cv::IMREAD_UNCHANGED);
}

// The standard CRC-32 of PNG chunks (ISO 3309), computed here rather than by zlib or libpng so
// that tests can forge chunks independently of the code under test.
std::uint32_t crc32(const unsigned char* data, std::size_t size) {
  std::uint32_t crc = 0xffffffffu;
  for (std::size_t i = 0; i < size; ++i) {
    crc ^= data[i];
    for (int k = 0; k < 8; ++k) {
      crc = crc & 1 ? 0xedb88320u ^ (crc >> 1) : crc >> 1;
    }
  }
  return crc ^ 0xffffffffu;
}

TEST(IoSupport, RandomImagesAreDeterministicAndVaried) {
  const cv::Mat a = random_image(5, 7, CV_8UC3, 3);
  EXPECT_EQ(max_difference(a, random_image(5, 7, CV_8UC3, 3)), 0);
  EXPECT_GT(max_difference(a, random_image(5, 7, CV_8UC3, 4)), 0);
  double low = 0, high = 0;
  cv::minMaxLoc(random_image(64, 64, CV_16UC1, 1).reshape(1), &low, &high);
  EXPECT_LT(low, 1000);
  EXPECT_GT(high, 64000);
  // The CRC of "IEND" as every PNG ends with it.
  EXPECT_EQ(crc32(reinterpret_cast<const unsigned char*>("IEND"), 4), 0xae426082u);
}

}  // namespace eq::iotest
