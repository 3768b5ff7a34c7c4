// Formats, their names, what each can hold, and the errors of impossible encodings.
#include "eq/io/frame.hpp"

#include <gtest/gtest.h>

#include <functional>

#include "eq/error.hpp"
#include "eq/io/codec.hpp"
#include "eq/io/frame_writer.hpp"

namespace eq::io {
namespace {

std::string frame_message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(IoFrame, ParsesFormatNames) {
  for (const auto& name : format_names()) {
    EXPECT_EQ(to_string(parse_format(name)), name);
  }
  EXPECT_EQ(parse_format("jpg"), Format::jpeg);
  EXPECT_THROW(parse_format("tiff"), UsageError);
  EXPECT_THROW(parse_format("PNG"), UsageError);
  const std::string message = frame_message_of([] { parse_format("pgn"); });
  EXPECT_NE(message.find("'pgn'"), std::string::npos) << message;
  EXPECT_NE(message.find("did you mean 'png'"), std::string::npos) << message;
}

TEST(IoFrame, FormatForPathFollowsTheExtension) {
  EXPECT_EQ(format_for_path("a/b.png"), Format::png);
  EXPECT_EQ(format_for_path("a/b.PNG"), Format::png);
  EXPECT_EQ(format_for_path("x.jpg"), Format::jpeg);
  EXPECT_EQ(format_for_path("x.JPEG"), Format::jpeg);
  for (const char* path : {"x.pgm", "x.ppm", "x.pnm", "x.pbm"}) {
    EXPECT_EQ(format_for_path(path), Format::pnm) << path;
  }
  EXPECT_EQ(format_for_path("dir.d/x.pam"), Format::pam);
  EXPECT_EQ(format_for_path("x.pfm"), Format::pfm);
  EXPECT_EQ(format_for_path("x.tif"), Format::png);
  EXPECT_EQ(format_for_path("noextension"), Format::png);
  EXPECT_EQ(format_for_path("pam"), Format::png);
}

TEST(IoFrame, CanHoldFollowsTheFormatsLimits) {
  struct Case {
    Format format;
    int type;
    bool expected;
  };
  const Case cases[] = {
      {Format::png, CV_8UC1, true},    {Format::png, CV_8UC2, true},
      {Format::png, CV_16UC4, true},   {Format::png, CV_32FC1, false},
      {Format::pam, CV_16UC2, true},   {Format::pam, CV_32FC3, false},
      {Format::pnm, CV_8UC3, true},    {Format::pnm, CV_16UC1, true},
      {Format::pnm, CV_8UC2, false},   {Format::pnm, CV_8UC4, false},
      {Format::jpeg, CV_8UC3, true},   {Format::jpeg, CV_8UC1, true},
      {Format::jpeg, CV_16UC3, false}, {Format::jpeg, CV_8UC4, false},
      {Format::pfm, CV_32FC1, true},   {Format::pfm, CV_32FC3, true},
      {Format::pfm, CV_32FC4, false},  {Format::pfm, CV_8UC1, false},
      {Format::png, CV_8SC1, false},   {Format::png, CV_64FC1, false},
  };
  for (const auto& c : cases) {
    EXPECT_EQ(can_hold(c.format, cv::Mat(2, 3, c.type)), c.expected)
        << to_string(c.format) << " " << describe_type(cv::Mat(2, 3, c.type));
  }
  EXPECT_FALSE(can_hold(Format::png, cv::Mat()));
}

TEST(IoFrame, OutputFormatKeepsTheInputsWhenItCan) {
  EXPECT_EQ(output_format(Format::pam, cv::Mat(2, 2, CV_8UC4)), Format::pam);
  EXPECT_EQ(output_format(Format::pnm, cv::Mat(2, 2, CV_16UC3)), Format::pnm);
  EXPECT_EQ(output_format(Format::pnm, cv::Mat(2, 2, CV_8UC4)), Format::png);
  EXPECT_EQ(output_format(Format::pfm, cv::Mat(2, 2, CV_32FC3)), Format::pfm);
  EXPECT_EQ(output_format(Format::png, cv::Mat(2, 2, CV_32FC1)), Format::pfm);
  // Re-encoding a JPEG would lose more: png instead.
  EXPECT_EQ(output_format(Format::jpeg, cv::Mat(2, 2, CV_8UC3)), Format::png);
  EXPECT_EQ(output_format(Format::other, cv::Mat(2, 2, CV_16UC1)), Format::png);
  EXPECT_EQ(output_format(Format::other, cv::Mat(2, 2, CV_32FC1)), Format::pfm);
  EXPECT_THROW(output_format(Format::png, cv::Mat(2, 2, CV_32FC2)), Error);
  EXPECT_THROW(output_format(Format::png, cv::Mat(2, 2, CV_64FC1)), Error);
}

TEST(IoFrame, EncodeRefusesImpossibleCombinationsNamingTheAlternatives) {
  struct Case {
    Format format;
    int type;
    const char* expected;
  };
  const Case cases[] = {
      {Format::jpeg, CV_16UC3,
       "cannot write a 16-bit RGB image as jpeg: formats that can hold it: png, pnm, pam"},
      {Format::png, CV_32FC1,
       "cannot write a 32-bit float gray image as png: formats that can "
       "hold it: pfm"},
      {Format::pfm, CV_32FC4, "cannot write a 32-bit float RGBA image as pfm: no format"},
      {Format::pnm, CV_8UC2,
       "cannot write a 8-bit gray+alpha image as pnm: formats that can hold it: png, pam"},
      {Format::pam, CV_64FC1, "cannot write a 64-bit float gray image as pam"},
  };
  for (const auto& c : cases) {
    const cv::Mat image(3, 4, c.type, cv::Scalar::all(0));
    const std::string message = frame_message_of([&] { encode(image, {c.format}); });
    EXPECT_EQ(message.rfind(c.expected, 0), 0u) << message;
  }
  EXPECT_EQ(frame_message_of([] { encode(cv::Mat(), {Format::png}); }),
            "cannot write an empty image");
}

TEST(IoFrame, SniffsMagicBytes) {
  const auto sniff = [](const std::string& bytes) {
    return sniff_format(
        ByteSpan(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size()));
  };
  EXPECT_EQ(sniff(std::string("\x89PNG\r\n\x1a\n", 8)), Format::png);
  EXPECT_EQ(sniff(std::string("\x89PNG\r\n\x1a", 7)), Format::other);
  EXPECT_EQ(sniff("\xff\xd8\xff\xe0"), Format::jpeg);
  EXPECT_EQ(sniff("P6\n"), Format::pnm);
  EXPECT_EQ(sniff("P1 "), Format::pnm);
  EXPECT_EQ(sniff("P7\n"), Format::pam);
  EXPECT_EQ(sniff("Pf\n"), Format::pfm);
  EXPECT_EQ(sniff("PF\n"), Format::pfm);
  EXPECT_EQ(sniff("P8\n"), Format::other);
  EXPECT_EQ(sniff("P6x"), Format::other);
  EXPECT_EQ(sniff("II*"), Format::other);
  EXPECT_EQ(sniff(""), Format::other);
}

}  // namespace
}  // namespace eq::io
