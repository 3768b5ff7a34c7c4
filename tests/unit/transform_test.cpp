// Affine2 against hand-computed values and OpenCV as the oracle of layout and angle sense.
#include "eq/transform.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <random>

#include "eq/error.hpp"
#include "eq/group.hpp"
#include "test_support.hpp"

namespace eq {
namespace {

Affine2 random_affine(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  Eigen::Matrix<double, 2, 3> rows;
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 3; ++c)
      rows(r, c) = u(rng);
  return Affine2::from_rows(rows);
}

TEST(Affine2, RowsTranslationAndApply) {
  Eigen::Matrix<double, 2, 3> rows;
  rows << 1, 2, 3, 4, 5, 6;
  const Affine2 a = Affine2::from_rows(rows);
  EXPECT_EQ(a.apply({1, 1}), Eigen::Vector2d(1 + 2 + 3, 4 + 5 + 6));
  EXPECT_EQ(a.apply_vector({1, 1}), Eigen::Vector2d(3, 9));
  EXPECT_EQ(a.rows(), rows);
  EXPECT_EQ(a.matrix().row(2), Eigen::RowVector3d(0, 0, 1));
  EXPECT_EQ(a.offset(), Eigen::Vector2d(3, 6));
  const Affine2 t = Affine2::translation(2.5, -1);
  EXPECT_EQ(t.apply({1, 1}), Eigen::Vector2d(3.5, 0));
  EXPECT_EQ(t.apply_vector({1, 1}), Eigen::Vector2d(1, 1));
  EXPECT_EQ(Affine2().apply({7, -2}), Eigen::Vector2d(7, -2));
  // The constructor forces an affine last row.
  Eigen::Matrix3d m = Eigen::Matrix3d::Constant(2.0);
  EXPECT_EQ(Affine2(m).matrix().row(2), Eigen::RowVector3d(0, 0, 1));
}

TEST(Affine2, CompositionIsFunctionComposition) {
  std::mt19937 rng(3);
  for (int k = 0; k < 100; ++k) {
    const Affine2 f = random_affine(rng);
    const Affine2 g = random_affine(rng);
    const Eigen::Vector2d p(std::uniform_real_distribution<double>(-9, 9)(rng), 0.25 * k);
    EXPECT_LE(((f * g).apply(p) - f.apply(g.apply(p))).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(Affine2, InverseAndSingular) {
  std::mt19937 rng(5);
  for (int k = 0; k < 100; ++k) {
    const Affine2 f = random_affine(rng);
    if (std::abs(f.linear().determinant()) < 1e-3)
      continue;
    const Affine2 inv = f.inverse();
    EXPECT_LE((f * inv).distance(Affine2()), 1e-9);
    EXPECT_LE((inv * f).distance(Affine2()), 1e-9);
  }
  Eigen::Matrix<double, 2, 3> singular;
  singular << 1, 2, 3, 2, 4, 5;
  EXPECT_THROW(Affine2::from_rows(singular).inverse(), Error);
  singular << 0, 0, 1, 0, 0, 1;
  EXPECT_THROW(Affine2::from_rows(singular).inverse(), Error);
}

TEST(Affine2, AboutFixesTheCentre) {
  const Eigen::Vector2d c(3.5, 2);
  for (int i = 0; i < 8; ++i) {
    const Eigen::Matrix2d l = Group::parse("D4").linear(i);
    const Affine2 a = Affine2::about(l, c);
    EXPECT_EQ(a.apply(c), c);
    const Eigen::Vector2d v(1.25, -3);
    EXPECT_EQ(a.apply(c + v), c + l * v);
    EXPECT_EQ(a.linear(), l);
  }
}

TEST(Affine2, MirrorsAndDistance) {
  const Group d4 = Group::parse("D4");
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(Affine2::about(d4.linear(i), {1, 1}).mirrors(), i >= 4);
  }
  EXPECT_DOUBLE_EQ(Affine2::translation(1, 2).distance(Affine2::translation(1.5, -1)), 3.0);
}

// rotation_angle() is the angle of the rotation part, CCW as displayed, in (-pi, pi].
double wrapped(double t) {
  double w = std::remainder(t, 2.0 * std::numbers::pi);  // [-pi, pi]
  if (w <= -std::numbers::pi)
    w += 2.0 * std::numbers::pi;
  return w;
}

TEST(Affine2, RotationAngleOfEveryElement) {
  for (const char* name : {"C1", "C2", "C4", "C8", "C12", "D1", "D2", "D4", "D6", "D12"}) {
    const Group g = Group::parse(name);
    for (int i = 0; i < g.order(); ++i) {
      SCOPED_TRACE(std::string(name) + " element " + std::to_string(i));
      const Affine2 a = Affine2::about(g.linear(i), {2.5, 7});
      const double expected = wrapped(g.angle(i));
      EXPECT_NEAR(a.rotation_angle(), expected, 1e-12);
      // The same for the inverse map, for products, and through a placement offset.
      const Affine2 inv = a.inverse();
      const double t = inv.rotation_angle();
      EXPECT_GT(t, -std::numbers::pi);
      EXPECT_LE(t, std::numbers::pi);
      EXPECT_NEAR(t, wrapped(g.angle(g.inverse(i))), 1e-12);
      const Affine2 placed = a * Affine2::translation(3, 0);
      EXPECT_NEAR(placed.rotation_angle(), expected, 1e-12);
    }
  }
}

// A half turn must come out as +pi however the -0.0 of its matrix entries fall (from a
// table, from an inverse, from a product, from JSON): the range is (-pi, pi].
TEST(Affine2, HalfTurnIsPlusPi) {
  const Group c2 = Group::parse("C2");
  const Group d2 = Group::parse("D2");
  std::vector<Affine2> half_turns = {
      Affine2::about(c2.linear(1), {1, 1}),
      Affine2::about(c2.linear(1), {1, 1}).inverse(),
      Affine2::about(Group::parse("C4").linear(1), {0, 0}) *
          Affine2::about(Group::parse("C4").linear(1), {0, 0}),
      Affine2::about(d2.linear(3), {4, 4}),
      Affine2::about(d2.linear(3), {4, 4}).inverse(),
  };
  Eigen::Matrix<double, 2, 3> rows;
  rows << -1.0, 0.0, 5.0, 0.0, -1.0, 5.0;  // +0.0 below the diagonal
  half_turns.push_back(Affine2::from_rows(rows));
  rows << -1.0, -0.0, 5.0, -0.0, -1.0, 5.0;
  half_turns.push_back(Affine2::from_rows(rows));
  for (std::size_t k = 0; k < half_turns.size(); ++k) {
    EXPECT_EQ(half_turns[k].rotation_angle(), std::numbers::pi) << "case " << k;
  }
}

// OpenCV's own rotation matrix (positive angle = counter-clockwise, origin top-left) is the
// conventions' R(t) about the centre: an independent oracle of sense and layout.
TEST(Affine2, MatchesOpenCvRotationMatrix) {
  const Group c12 = Group::parse("C12");
  const cv::Point2f centre(4.5f, 3.0f);
  for (int i = 0; i < 12; ++i) {
    const cv::Mat m = cv::getRotationMatrix2D(centre, 30.0 * i, 1.0);
    const cv::Matx23d got = Affine2::about(c12.linear(i), {4.5, 3.0}).to_cv();
    for (int r = 0; r < 2; ++r)
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(got(r, c), m.at<double>(r, c), 1e-12);
  }
}

// to_cv() is the src -> dst matrix cv::warpAffine takes: a quarter turn about the centre of an
// odd square equals cv::rotate(ROTATE_90_COUNTERCLOCKWISE), and a translation moves pixels.
TEST(Affine2, ToCvDrivesWarpAffine) {
  const cv::Mat image = test::random_image({7, 7}, CV_8UC3, 11);
  const Affine2 turn = Affine2::about(Group::parse("C4").linear(1), {3, 3});
  cv::Mat warped;
  cv::warpAffine(image, warped, cv::Mat(turn.to_cv()), image.size(), cv::INTER_NEAREST);
  cv::Mat rotated;
  cv::rotate(image, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
  EXPECT_TRUE(test::same_bytes(warped, rotated));

  cv::Mat dot(5, 6, CV_8UC1, cv::Scalar(0));
  dot.at<unsigned char>(0, 0) = 200;
  cv::Mat moved;
  cv::warpAffine(dot, moved, cv::Mat(Affine2::translation(2, 1).to_cv()), dot.size(),
                 cv::INTER_NEAREST);
  EXPECT_EQ(moved.at<unsigned char>(1, 2), 200);  // (x, y) = (2, 1): row 1, column 2
  EXPECT_EQ(cv::countNonZero(moved), 1);
}

}  // namespace
}  // namespace eq
