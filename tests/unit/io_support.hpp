#pragma once
// Helpers of the io_*_test.cpp files, defined in io_support_test.cpp: deterministic test
// images, comparisons, temporary folders and files, and an independent CRC-32. Nothing here
// uses eq::io, so the tests' oracles stay independent of the code under test.

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>

namespace eq::iotest {

cv::Mat random_image(int rows, int cols, int type, unsigned seed = 1);
double max_difference(const cv::Mat& a, const cv::Mat& b);
cv::Mat bgr_to_rgb(const cv::Mat& image);
// A fresh folder, removed when the test program ends.
std::string temp_dir();
void write_file(const std::string& path, const std::string& bytes);
std::string read_file(const std::string& path);
// Decodes with OpenCV's imgcodecs (the independent oracle), channels as OpenCV gives them.
cv::Mat imdecode(const std::string& bytes);
// The CRC-32 of PNG chunks (ISO 3309).
std::uint32_t crc32(const unsigned char* data, std::size_t size);

}  // namespace eq::iotest
