// The imgproc operations reached through eq_imgproc.so: the same pixels as OpenCV's own calls
// (linked into the tests), OpenCV's failures as eq::Error, and the message when the plug-in is
// missing.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "eq/error.hpp"
#include "eq/imgproc.hpp"
#include "test_support.hpp"

namespace eq {
namespace {

using eq::test::error_of;
using eq::test::same_bytes;

#define REQUIRE_IMGPROC_PLUGIN()                                                              \
  do {                                                                                        \
    if (!imgproc_plugin().loaded()) {                                                         \
      GTEST_SKIP() << imgproc_plugin().problem << " (build the eq_imgproc target: make all)"; \
    }                                                                                         \
  } while (false)

std::vector<cv::Mat> inputs() {
  std::vector<cv::Mat> images = {
      eq::test::random_image({1, 1}, CV_8UC1, 1),     eq::test::random_image({3, 5}, CV_8UC3, 2),
      eq::test::random_image({7, 4}, CV_16UC1, 3),    eq::test::random_image({9, 6}, CV_32FC4, 4),
      eq::test::random_image({225, 224}, CV_8UC3, 5),
  };
  if (eq::test::have_skimage()) {
    images.push_back(eq::test::photo_sized(eq::test::photo_names().front(), {320, 160}));
  }
  return images;
}

TEST(Imgproc, WarpAffineIsOpenCVsWarpAffine) {
  REQUIRE_IMGPROC_PLUGIN();
  const double a = 0.7;
  for (const cv::Mat& image : inputs()) {
    const cv::Matx23d map(std::cos(a), std::sin(a), 1.25, -std::sin(a), std::cos(a), 2.5);
    const cv::Size size(image.cols + 3, image.rows + 1);
    for (const int interpolation : {cv::INTER_LINEAR, cv::INTER_NEAREST}) {
      cv::Mat want;
      cv::warpAffine(image, want, map, size, interpolation, cv::BORDER_CONSTANT,
                     cv::Scalar::all(7));
      const cv::Mat got = warp_affine(image, map, size, interpolation, 7, "turn it");
      EXPECT_TRUE(same_bytes(got, want)) << image.size() << " interpolation " << interpolation;
    }
  }
}

TEST(Imgproc, ResizeAndCvtColorAreOpenCVs) {
  REQUIRE_IMGPROC_PLUGIN();
  for (const cv::Mat& image : inputs()) {
    for (const int interpolation : {cv::INTER_AREA, cv::INTER_LINEAR, cv::INTER_NEAREST}) {
      cv::Mat want;
      cv::resize(image, want, {11, 13}, 0, 0, interpolation);
      cv::Mat got = image.clone();
      resize(got, got, {11, 13}, interpolation);  // in place, as the ONNX pre-processing does
      EXPECT_TRUE(same_bytes(got, want)) << image.size() << " interpolation " << interpolation;
    }
    if (image.channels() == 3) {
      cv::Mat want;
      cv::cvtColor(image, want, cv::COLOR_RGB2GRAY);
      cv::Mat got = image.clone();
      cvt_color(got, got, cv::COLOR_RGB2GRAY);
      EXPECT_TRUE(same_bytes(got, want)) << image.size();
    }
  }
}

TEST(Imgproc, DrawingIsOpenCVsDrawing) {
  REQUIRE_IMGPROC_PLUGIN();
  const cv::Mat canvas = eq::test::random_image({97, 61}, CV_8UC3, 4);
  const cv::Scalar colour(250, 40, 90);
  for (const int line : {cv::LINE_8, cv::LINE_AA}) {
    cv::Mat want = canvas.clone(), got = canvas.clone();
    cv::putText(want, "eq-check 0.42 FAIL", {3, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.42, colour, 1,
                line);
    draw_text(got, "eq-check 0.42 FAIL", {3, 30}, 0.42, colour, 1, line);
    EXPECT_TRUE(same_bytes(got, want)) << "text, line type " << line;
    for (const int thickness : {2, static_cast<int>(cv::FILLED)}) {
      cv::circle(want, {40, 20}, 7, colour, thickness, line);
      draw_circle(got, {40, 20}, 7, colour, thickness, line);
      EXPECT_TRUE(same_bytes(got, want)) << "circle " << thickness << ", line type " << line;
    }
    cv::arrowedLine(want, {10, 50}, {50, 80}, colour, 2, line, 0, 0.3);
    draw_arrow(got, {10, 50}, {50, 80}, colour, 2, line, 0.3);
    EXPECT_TRUE(same_bytes(got, want)) << "arrow, line type " << line;
  }
  cv::Mat want = canvas.clone(), got = canvas.clone();
  cv::rectangle(want, cv::Rect(5, 6, 30, 40), colour, 3);
  draw_rectangle(got, cv::Rect(5, 6, 30, 40), colour, 3);
  EXPECT_TRUE(same_bytes(got, want)) << "rectangle";
  int baseline = 0;
  EXPECT_EQ(text_size("canon C4 element 3", 0.48, 1),
            cv::getTextSize("canon C4 element 3", cv::FONT_HERSHEY_SIMPLEX, 0.48, 1, &baseline));
}

TEST(Imgproc, OpenCVsFailuresBecomeErrors) {
  REQUIRE_IMGPROC_PLUGIN();
  const cv::Mat grey(4, 4, CV_8UC1, cv::Scalar(3));
  cv::Mat out;
  const std::string message = error_of([&] { cvt_color(grey, out, cv::COLOR_RGB2GRAY); });
  EXPECT_EQ(message.rfind("cannot convert an image's colours: ", 0), 0u) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  const std::string empty = error_of([&] { resize(grey, out, {0, 0}, cv::INTER_AREA); });
  EXPECT_EQ(empty.rfind("cannot resize an image: ", 0), 0u) << empty;
}

TEST(Imgproc, AMissingPlugInIsNamedWithTheFoldersSearched) {
  const ImgprocPlugin missing = load_imgproc_plugin({"/nonexistent/eq"});
  EXPECT_FALSE(missing.loaded());
  EXPECT_EQ(missing.problem,
            "the imgproc plug-in eq_imgproc.so was not found (searched: /nonexistent/eq)");
}

}  // namespace
}  // namespace eq
