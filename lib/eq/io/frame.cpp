#include "eq/io/frame.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "eq/diagnostics.hpp"
#include "eq/error.hpp"

namespace eq::io {
namespace {

const char* depth_name(int depth) {
  switch (depth) {
    case CV_8U:
      return "8-bit";
    case CV_8S:
      return "8-bit signed";
    case CV_16U:
      return "16-bit";
    case CV_16S:
      return "16-bit signed";
    case CV_32S:
      return "32-bit integer";
    case CV_32F:
      return "32-bit float";
    case CV_64F:
      return "64-bit float";
    case CV_16F:
      return "16-bit float";
  }
  return "unknown-depth";
}

std::string channels_name(int channels) {
  switch (channels) {
    case 1:
      return "gray";
    case 2:
      return "gray+alpha";
    case 3:
      return "RGB";
    case 4:
      return "RGBA";
  }
  return std::to_string(channels) + "-channel";
}

}  // namespace

std::vector<std::string> format_names() {
  return {"png", "jpeg", "pnm", "pam", "pfm"};
}

Format parse_format(const std::string& name) {
  if (name == "png") {
    return Format::png;
  }
  if (name == "jpeg" || name == "jpg") {
    return Format::jpeg;
  }
  if (name == "pnm") {
    return Format::pnm;
  }
  if (name == "pam") {
    return Format::pam;
  }
  if (name == "pfm") {
    return Format::pfm;
  }
  throw UsageError("unknown image format " + quote(name) + did_you_mean(name, format_names()) +
                   "; known: png, jpeg, pnm, pam, pfm");
}

std::string to_string(Format format) {
  switch (format) {
    case Format::png:
      return "png";
    case Format::jpeg:
      return "jpeg";
    case Format::pnm:
      return "pnm";
    case Format::pam:
      return "pam";
    case Format::pfm:
      return "pfm";
    case Format::other:
      return "other";
  }
  return "other";
}

Format format_for_path(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".jpg" || ext == ".jpeg") {
    return Format::jpeg;
  }
  if (ext == ".pgm" || ext == ".ppm" || ext == ".pnm" || ext == ".pbm") {
    return Format::pnm;
  }
  if (ext == ".pam") {
    return Format::pam;
  }
  if (ext == ".pfm") {
    return Format::pfm;
  }
  return Format::png;
}

std::string describe_type(const cv::Mat& image) {
  return std::string(depth_name(image.depth())) + " " + channels_name(image.channels());
}

bool can_hold(Format format, const cv::Mat& image) {
  const int depth = image.depth();
  const int channels = image.channels();
  const bool integer = depth == CV_8U || depth == CV_16U;
  if (image.empty() || image.dims != 2) {
    return false;
  }
  switch (format) {
    case Format::png:
    case Format::pam:
      return integer && channels >= 1 && channels <= 4;
    case Format::pnm:
      return integer && (channels == 1 || channels == 3);
    case Format::jpeg:
      return depth == CV_8U && (channels == 1 || channels == 3);
    case Format::pfm:
      return depth == CV_32F && (channels == 1 || channels == 3);
    case Format::other:
      return false;
  }
  return false;
}

void check_can_hold(Format format, const cv::Mat& image) {
  if (can_hold(format, image)) {
    return;
  }
  if (image.empty()) {
    throw Error("cannot write an empty image");
  }
  std::string able;
  for (const auto& name : format_names()) {
    if (can_hold(parse_format(name), image)) {
      able += (able.empty() ? "" : ", ") + name;
    }
  }
  throw Error("cannot write a " + describe_type(image) + " image as " + to_string(format) + ": " +
              (able.empty() ? "no format eq-tools writes can hold it"
                            : "formats that can hold it: " + able));
}

Format output_format(Format input, const cv::Mat& image) {
  if (input != Format::jpeg && input != Format::other && can_hold(input, image)) {
    return input;
  }
  if (can_hold(Format::png, image)) {
    return Format::png;
  }
  if (can_hold(Format::pfm, image)) {
    return Format::pfm;
  }
  check_can_hold(Format::png, image);  // throws, naming the image's type
  return Format::png;
}

}  // namespace eq::io
