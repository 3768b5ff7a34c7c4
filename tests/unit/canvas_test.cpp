// The canvas policies (conventions section 2) against the integer oracle of test_support.
#include "eq/canvas.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>

#include "eq/error.hpp"
#include "test_support.hpp"

namespace eq {
namespace {

const CanvasPolicy kPolicies[] = {CanvasPolicy::square, CanvasPolicy::keep, CanvasPolicy::diagonal};

std::vector<cv::Size> canvas_sizes() {
  auto sizes = test::odd_sizes();
  for (cv::Size s : {cv::Size(3, 4), cv::Size(4, 3), cv::Size(6, 8), cv::Size(5, 12),
                     cv::Size(1, 100), cv::Size(100, 1), cv::Size(20, 21), cv::Size(640, 480)})
    sizes.push_back(s);
  return sizes;
}

TEST(Canvas, ParsesPolicies) {
  EXPECT_EQ(parse_canvas_policy("square"), CanvasPolicy::square);
  EXPECT_EQ(parse_canvas_policy("keep"), CanvasPolicy::keep);
  EXPECT_EQ(parse_canvas_policy("diagonal"), CanvasPolicy::diagonal);
  for (CanvasPolicy p : kPolicies)
    EXPECT_EQ(parse_canvas_policy(to_string(p)), p);
  EXPECT_EQ(canvas_policy_names(), (std::vector<std::string>{"square", "keep", "diagonal"}));
  try {
    parse_canvas_policy("sqare");
    ADD_FAILURE() << "accepted 'sqare'";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("'sqare'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_canvas_policy(""), UsageError);
  EXPECT_THROW(parse_canvas_policy("Square"), UsageError);
}

TEST(Canvas, SizesAndOffsetsMatchTheConventions) {
  for (cv::Size input : canvas_sizes()) {
    for (CanvasPolicy policy : kPolicies) {
      SCOPED_TRACE(std::to_string(input.width) + "x" + std::to_string(input.height) + " " +
                   to_string(policy));
      const Canvas c = make_canvas(input, policy);
      const test::OracleCanvas o = test::oracle_canvas(input, policy);
      EXPECT_EQ(c.input, input);
      EXPECT_EQ(c.size, o.size);
      EXPECT_EQ(c.offset, o.offset);
      EXPECT_EQ(c.centre(), Eigen::Vector2d((o.size.width - 1) / 2.0, (o.size.height - 1) / 2.0));
      EXPECT_EQ(c.placement().apply({0, 0}), Eigen::Vector2d(o.offset.x, o.offset.y));
      EXPECT_EQ(c.placement().linear(), Eigen::Matrix2d::Identity());
      if (policy != CanvasPolicy::keep) {
        EXPECT_EQ(c.size.width, c.size.height);
      }
    }
  }
  // Hand-checked values.
  EXPECT_EQ(make_canvas({3, 5}, CanvasPolicy::square).offset, cv::Point(1, 0));
  EXPECT_EQ(make_canvas({320, 160}, CanvasPolicy::square).offset, cv::Point(0, 80));
  EXPECT_EQ(make_canvas({225, 224}, CanvasPolicy::square).offset, cv::Point(0, 0));  // floor(1/2)
  EXPECT_EQ(make_canvas({3, 4}, CanvasPolicy::diagonal).size, cv::Size(5, 5));       // exactly 5
  EXPECT_EQ(make_canvas({2, 2}, CanvasPolicy::diagonal).size, cv::Size(3, 3));       // 2.83 -> 3
  EXPECT_EQ(make_canvas({1, 1}, CanvasPolicy::diagonal).size, cv::Size(2, 2));       // 1.41 -> 2
}

// On the diagonal canvas no input pixel centre leaves the canvas under any rotation about the
// centre (the sufficient condition |p - c| <= S/2, checked at every input corner).
TEST(Canvas, DiagonalCanvasHoldsEveryRotation) {
  for (cv::Size input : canvas_sizes()) {
    const Canvas c = make_canvas(input, CanvasPolicy::diagonal);
    const Eigen::Vector2d centre = c.centre();
    for (int corner = 0; corner < 4; ++corner) {
      const Eigen::Vector2d p(c.offset.x + (corner & 1 ? input.width - 1 : 0),
                              c.offset.y + (corner & 2 ? input.height - 1 : 0));
      for (int degree = 0; degree < 360; ++degree) {
        const double t = degree * std::numbers::pi / 180.0;
        const Eigen::Vector2d d = p - centre;
        const Eigen::Vector2d q =
            centre + Eigen::Vector2d(std::cos(t) * d.x() + std::sin(t) * d.y(),
                                     -std::sin(t) * d.x() + std::cos(t) * d.y());
        EXPECT_GE(q.x(), -0.5 - 1e-9);
        EXPECT_GE(q.y(), -0.5 - 1e-9);
        EXPECT_LE(q.x(), c.size.width - 0.5 + 1e-9);
        EXPECT_LE(q.y(), c.size.height - 0.5 + 1e-9);
      }
    }
  }
}

TEST(Canvas, RejectsEmptyInputs) {
  for (CanvasPolicy policy : kPolicies) {
    EXPECT_THROW(make_canvas({0, 0}, policy), Error);
    EXPECT_THROW(make_canvas({0, 5}, policy), Error);
    EXPECT_THROW(make_canvas({5, -1}, policy), Error);
  }
}

TEST(Canvas, PlacesTheImagePixelByPixel) {
  for (cv::Size input : test::small_sizes()) {
    for (CanvasPolicy policy : kPolicies) {
      for (int type : {CV_8UC1, CV_8UC3, CV_16UC4, CV_32FC1}) {
        const cv::Mat image = test::random_image(input, type, unsigned(input.area() + type));
        const Canvas c = make_canvas(input, policy);
        for (double fill : {0.0, 7.0}) {
          const cv::Mat placed = place_on_canvas(image, c, fill);
          EXPECT_TRUE(test::same_bytes(placed, test::oracle_place(image, policy, fill)))
              << input << " " << to_string(policy) << " type " << type << " fill " << fill;
        }
      }
    }
  }
  // A canvas of the image's own size returns the image (no copy).
  const cv::Mat square = test::random_image({4, 4}, CV_8UC3, 1);
  EXPECT_EQ(place_on_canvas(square, make_canvas({4, 4}, CanvasPolicy::square), 0).data,
            square.data);
}

}  // namespace
}  // namespace eq
