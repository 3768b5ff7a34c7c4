// Orbits: every exact element against the plain-loop oracle of test_support (integer
// arithmetic from the conventions' formula), against cv::rotate / cv::flip and np.rot90 literals,
// the transform matrices against the pixels they move, the disk mask, and warp_image.
#include "eq/orbit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <random>

#include "eq/error.hpp"
#include "eq/record.hpp"
#include "test_support.hpp"

namespace eq {
namespace {

const CanvasPolicy kPolicies[] = {CanvasPolicy::square, CanvasPolicy::keep, CanvasPolicy::diagonal};
const char* const kExactGroups[] = {"C1", "C2", "C4", "D1", "D2", "D4"};

std::string describe(cv::Size s, CanvasPolicy p, const std::string& group, int i) {
  return std::to_string(s.width) + "x" + std::to_string(s.height) + " " + to_string(p) + " " +
         group + " element " + std::to_string(i);
}

// The test image of a size: a photograph when available (RGB), random bytes otherwise.
cv::Mat test_image(cv::Size size) {
  if (test::have_skimage())
    return test::photo_sized("astronaut.png", size);
  return test::random_image(size, CV_8UC3, unsigned(size.area()));
}

void check_against_oracle(const cv::Mat& image, const std::string& group_name, CanvasPolicy policy,
                          double fill) {
  const OrbitSpec spec = test::make_spec(group_name, policy, fill);
  const Orbit orbit(image, spec);
  const test::OracleCanvas oc = test::oracle_canvas(image.size(), policy);
  ASSERT_EQ(orbit.canvas().size, oc.size);
  ASSERT_EQ(orbit.canvas().offset, oc.offset);
  ASSERT_TRUE(test::same_bytes(orbit.canvas_image(), test::oracle_place(image, policy, fill)));
  for (int i = 0; i < orbit.size(); ++i) {
    SCOPED_TRACE(describe(image.size(), policy, group_name, i));
    const auto expected = test::oracle_element(image, spec.group, i, policy, fill);
    const ElementGeometry geometry = orbit.geometry(i);
    EXPECT_EQ(geometry.index, i);
    EXPECT_EQ(geometry.size, oc.size);
    EXPECT_EQ(geometry.exact, expected.has_value());
    if (!expected)
      continue;
    const cv::Mat& got = orbit.element(i);
    EXPECT_EQ(got.size(), oc.size);
    EXPECT_TRUE(test::same_bytes(got, *expected));
  }
}

// Every element of C1 C2 C4 D1 D2 D4 (and the exact elements of C8), every size, every canvas
// policy, byte for byte against the oracle.
TEST(Orbit, ExactElementsMatchThePlainLoopOracle) {
  for (cv::Size size : test::odd_sizes()) {
    const cv::Mat image = test_image(size);
    for (CanvasPolicy policy : kPolicies) {
      for (const char* group : kExactGroups)
        check_against_oracle(image, group, policy, 0.0);
      check_against_oracle(image, "C8", policy, 0.0);
    }
  }
}

// Depths and channel counts: 16-bit, float, 1 and 4 channels (RGB + height), and a fill value.
TEST(Orbit, ExactElementsOfEveryDepthMatchTheOracle) {
  for (cv::Size size : test::small_sizes()) {
    const cv::Mat rgb = test_image(size);
    cv::Mat gray;
    cv::cvtColor(rgb, gray, cv::COLOR_RGB2GRAY);
    const cv::Mat height = test::random_image(size, CV_8UC1, 99);
    const std::vector<cv::Mat> images = {test::to_u16(rgb),
                                         test::to_f32(rgb),
                                         gray,
                                         test::with_height(rgb, height),
                                         test::with_height(test::to_u16(rgb), height),
                                         test::with_height(test::to_f32(rgb), height),
                                         test::random_image(size, CV_32FC2, 5)};
    for (const cv::Mat& image : images) {
      for (CanvasPolicy policy : kPolicies) {
        check_against_oracle(image, "D4", policy, 0.0);
        check_against_oracle(image, "C4", policy, 3.0);
      }
    }
  }
}

// Quarter turns are cv::rotate(ROTATE_90_COUNTERCLOCKWISE) (np.rot90's sense) of the canvas;
// the mirror f is cv::flip about the vertical axis, applied before the rotation.
TEST(Orbit, QuarterTurnsAreCvRotate) {
  const cv::RotateFlags turns[3] = {cv::ROTATE_90_COUNTERCLOCKWISE, cv::ROTATE_180,
                                    cv::ROTATE_90_CLOCKWISE};
  for (cv::Size size : test::odd_sizes()) {
    const cv::Mat image = test_image(size);
    for (CanvasPolicy policy : {CanvasPolicy::square, CanvasPolicy::diagonal}) {
      const Orbit orbit(image, test::make_spec("D4", policy));
      const cv::Mat canvas = test::oracle_place(image, policy, 0.0);
      cv::Mat mirrored;
      cv::flip(canvas, mirrored, 1);
      EXPECT_TRUE(test::same_bytes(orbit.element(4), mirrored));
      for (int k = 1; k < 4; ++k) {
        cv::Mat rotated;
        cv::rotate(canvas, rotated, turns[k - 1]);
        EXPECT_TRUE(test::same_bytes(orbit.element(k), rotated)) << size << " r^" << k;
        cv::rotate(mirrored, rotated, turns[k - 1]);
        EXPECT_TRUE(test::same_bytes(orbit.element(4 + k), rotated)) << size << " r^" << k << " f";
      }
    }
  }
}

cv::Mat literal(int rows, int cols, std::initializer_list<int> values) {
  cv::Mat m(rows, cols, CV_8UC1);
  auto it = values.begin();
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x)
      m.at<unsigned char>(y, x) = static_cast<unsigned char>(*it++);
  return m;
}

// Literal values from numpy: np.rot90([[1,2],[3,4]]) == [[2,4],[1,3]],
// np.rot90(np.fliplr([[1,2],[3,4]])) == [[1,3],[2,4]].
TEST(Orbit, AgreesWithNumpyRot90Literals) {
  const cv::Mat a = literal(2, 2, {1, 2, 3, 4});
  const Orbit d4(a, test::make_spec("D4"));
  EXPECT_TRUE(test::same_bytes(d4.element(1), literal(2, 2, {2, 4, 1, 3})));
  EXPECT_TRUE(test::same_bytes(d4.element(2), literal(2, 2, {4, 3, 2, 1})));
  EXPECT_TRUE(test::same_bytes(d4.element(3), literal(2, 2, {3, 1, 4, 2})));
  EXPECT_TRUE(test::same_bytes(d4.element(4), literal(2, 2, {2, 1, 4, 3})));
  EXPECT_TRUE(test::same_bytes(d4.element(5), literal(2, 2, {1, 3, 2, 4})));
  // A 3x2 input is padded to 3x3 with offset (0, floor(1/2)) = (0, 0), then turned:
  // np.rot90([[1,2,3],[4,5,6],[0,0,0]]) == [[3,6,0],[2,5,0],[1,4,0]].
  const Orbit c4(literal(2, 3, {1, 2, 3, 4, 5, 6}), test::make_spec("C4"));
  EXPECT_TRUE(test::same_bytes(c4.canvas_image(), literal(3, 3, {1, 2, 3, 4, 5, 6, 0, 0, 0})));
  EXPECT_TRUE(test::same_bytes(c4.element(1), literal(3, 3, {3, 6, 0, 2, 5, 0, 1, 4, 0})));
}

// Keep policy: a quarter turn of a non-square image is exact only when W - H is even.
TEST(Orbit, KeepPolicyIsInexactForOddDifferenceAndOddTurns) {
  for (cv::Size size : {cv::Size(3, 4), cv::Size(225, 224), cv::Size(6, 3), cv::Size(3, 5),
                        cv::Size(320, 160), cv::Size(2, 2), cv::Size(1, 2)}) {
    const bool odd = (size.width - size.height) % 2 != 0;
    const OrbitSpec spec = test::make_spec("D4", CanvasPolicy::keep);
    for (int i = 0; i < 8; ++i) {
      const bool odd_turn = (i % 4) % 2 == 1;
      EXPECT_EQ(element_geometry(spec, size, i).exact, !(odd && odd_turn)) << size << " " << i;
    }
  }
  // The inexact ones are interpolated, and the record says so.
  const cv::Mat image = test_image({6, 3});
  const Orbit orbit(image, test::make_spec("C4", CanvasPolicy::keep));
  EXPECT_FALSE(orbit.geometry(1).exact);
  EXPECT_EQ(orbit.element(1).size(), cv::Size(6, 3));
  EXPECT_FALSE(make_record(orbit.spec(), image.size(), 1).exact);
  EXPECT_TRUE(make_record(orbit.spec(), image.size(), 2).exact);
}

// The geometry's matrix (and the record's to_canonical) sends every input pixel to the element
// pixel that holds its value; from_canonical sends it back. Labels make every pixel distinct.
TEST(Orbit, ToCanonicalMapsEveryPixelToItsValue) {
  auto sizes = test::odd_sizes();
  sizes.push_back({6, 4});
  sizes.push_back({9, 2});
  for (cv::Size size : sizes) {
    const cv::Mat labels = test::label_image(size);
    for (CanvasPolicy policy : kPolicies) {
      for (const char* group : {"C2", "C4", "D4", "D1", "D2", "C8"}) {
        const OrbitSpec spec = test::make_spec(group, policy);
        const Orbit orbit(labels, spec);
        for (int i = 0; i < orbit.size(); ++i) {
          const ElementGeometry geometry = orbit.geometry(i);
          if (!geometry.exact)
            continue;
          SCOPED_TRACE(describe(size, policy, group, i));
          const TransformRecord record = make_record(spec, size, i);
          EXPECT_EQ(record.to_canonical.distance(geometry.to_element), 0.0);
          EXPECT_LE((record.to_canonical * record.from_canonical).distance(Affine2()), 1e-12);
          const cv::Mat& element = orbit.element(i);
          int wrong = 0;
          int outside = 0;
          for (int y = 0; y < size.height; ++y) {
            for (int x = 0; x < size.width; ++x) {
              const Eigen::Vector2d q = record.to_canonical.apply({x, y});
              const Eigen::Vector2d back = record.from_canonical.apply(q);
              if ((back - Eigen::Vector2d(x, y)).cwiseAbs().maxCoeff() > 1e-9)
                ++wrong;
              const long qx = std::lround(q.x());
              const long qy = std::lround(q.y());
              if (std::abs(q.x() - double(qx)) > 1e-9 || std::abs(q.y() - double(qy)) > 1e-9) {
                ++wrong;
                continue;
              }
              if (qx < 0 || qy < 0 || qx >= element.cols || qy >= element.rows) {
                ++outside;  // keep policy crops
                continue;
              }
              if (element.at<unsigned short>(int(qy), int(qx)) != labels.at<unsigned short>(y, x))
                ++wrong;
            }
          }
          EXPECT_EQ(wrong, 0);
          if (policy != CanvasPolicy::keep) {
            // Each element pixel outside the input's image is the fill (0): nothing is invented.
            EXPECT_EQ(outside, 0);
          }
          EXPECT_EQ(cv::countNonZero(element), size.area() - outside);
        }
      }
    }
  }
}

// The matrices agree with the oracle's integer point map.
TEST(Orbit, GeometryMatchesTheOraclePointMap) {
  for (cv::Size size : test::odd_sizes()) {
    for (CanvasPolicy policy : kPolicies) {
      const OrbitSpec spec = test::make_spec("D4", policy);
      const test::OracleCanvas oc = test::oracle_canvas(size, policy);
      for (int i = 0; i < 8; ++i) {
        const ElementGeometry g = element_geometry(spec, size, i);
        const test::OracleElement e = test::oracle_decompose(spec.group, i);
        for (cv::Point p :
             {cv::Point(0, 0), cv::Point(size.width - 1, 0), cv::Point(0, size.height - 1),
              cv::Point(size.width / 2, size.height / 3)}) {
          const auto q = test::oracle_map_point(oc.size, e.mirror, e.quarter_turns, p + oc.offset);
          ASSERT_EQ(q.has_value(), g.exact) << describe(size, policy, "D4", i);
          if (!q)
            continue;
          EXPECT_EQ(g.to_element.apply({p.x, p.y}), Eigen::Vector2d(q->x, q->y))
              << describe(size, policy, "D4", i);
        }
      }
    }
  }
}

TEST(Orbit, DiskMaskMatchesTheOracle) {
  for (cv::Size size : {cv::Size(1, 1), cv::Size(2, 2), cv::Size(7, 7), cv::Size(8, 8),
                        cv::Size(9, 4), cv::Size(31, 30), cv::Size(64, 64)}) {
    for (double fill : {0.0, 200.0}) {
      cv::Mat image = test::random_image(size, CV_8UC3, 4);
      const cv::Mat expected = test::oracle_masked(image, fill);
      apply_disk_mask(image, fill);
      EXPECT_TRUE(test::same_bytes(image, expected)) << size << " fill " << fill;
    }
  }
  // In an orbit: the canvas is masked, exact elements are exact turns of the masked canvas
  // (the disk is symmetric under D4), inexact ones are masked after interpolation.
  const cv::Mat image = test_image({33, 21});
  for (const char* group : {"D4", "C8"}) {
    const OrbitSpec spec = test::make_spec(group, CanvasPolicy::square, 9.0, true);
    const Orbit orbit(image, spec);
    const cv::Mat masked = test::oracle_masked(test::oracle_place(image, spec.canvas, 9.0), 9.0);
    EXPECT_TRUE(test::same_bytes(orbit.canvas_image(), masked));
    const cv::Mat outside = test::oracle_disk(orbit.canvas().size) == 0;
    for (int i = 0; i < orbit.size(); ++i) {
      const test::OracleElement e = test::oracle_decompose(spec.group, i);
      if (e.quarter_turns >= 0) {
        const auto expected = test::oracle_act(masked, e.mirror, e.quarter_turns, 9.0);
        ASSERT_TRUE(expected);
        EXPECT_TRUE(test::same_bytes(orbit.element(i), *expected)) << group << " " << i;
      } else {
        cv::Mat fill_check;
        cv::inRange(orbit.element(i), cv::Scalar::all(9), cv::Scalar::all(9), fill_check);
        cv::Mat not_fill_outside;
        cv::bitwise_and(outside, fill_check == 0, not_fill_outside);
        EXPECT_EQ(cv::countNonZero(not_fill_outside), 0) << group << " " << i;
      }
    }
  }
  // The input image is not changed by masking.
  const cv::Mat square = test_image({16, 16});
  const cv::Mat before = square.clone();
  const Orbit orbit(square, test::make_spec("C4", CanvasPolicy::square, 0, true));
  EXPECT_TRUE(test::same_bytes(square, before));
}

// A signed permutation of the axes with an integer shift, as an Affine2.
Affine2 signed_permutation(int which, int dx, int dy) {
  Eigen::Matrix2d l = Eigen::Matrix2d::Zero();
  const bool swap = which & 1;
  const double sx = which & 2 ? -1.0 : 1.0;
  const double sy = which & 4 ? -1.0 : 1.0;
  if (swap) {
    l(0, 1) = sx;
    l(1, 0) = sy;
  } else {
    l(0, 0) = sx;
    l(1, 1) = sy;
  }
  Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
  m.topLeftCorner<2, 2>() = l;
  m(0, 2) = dx;
  m(1, 2) = dy;
  return Affine2(m);
}

// out(q) = image(p) where q = A p + b, by a loop over source pixels in integers.
cv::Mat oracle_warp(const cv::Mat& image, int which, int dx, int dy, cv::Size size, double fill) {
  cv::Mat out(size, image.type(), cv::Scalar::all(fill));
  const bool swap = which & 1;
  const int sx = which & 2 ? -1 : 1;
  const int sy = which & 4 ? -1 : 1;
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      const int qx = sx * (swap ? y : x) + dx;
      const int qy = sy * (swap ? x : y) + dy;
      if (qx < 0 || qy < 0 || qx >= size.width || qy >= size.height)
        continue;
      std::memcpy(out.ptr(qy, qx), image.ptr(y, x), image.elemSize());
    }
  }
  return out;
}

TEST(WarpImage, SignedPermutationsAreExact) {
  std::mt19937 rng(17);
  std::uniform_int_distribution<int> dim(1, 12);
  std::uniform_int_distribution<int> shift(-14, 26);
  const int types[] = {CV_8UC1, CV_8UC3, CV_16UC1, CV_16UC4, CV_32FC1, CV_32FC3};
  for (int k = 0; k < 400; ++k) {
    const cv::Size in(dim(rng), dim(rng));
    const cv::Size out(dim(rng), dim(rng));
    const int which = k % 8;
    const int dx = shift(rng);
    const int dy = shift(rng);
    const int type = types[k % 6];
    const cv::Mat image = test::random_image(in, type, unsigned(k));
    const Affine2 map = signed_permutation(which, dx, dy);
    ASSERT_TRUE(is_grid_permutation(map));
    const double fill = k % 3;
    const cv::Mat got = warp_image(image, map, out, Interpolation::bilinear, fill);
    EXPECT_TRUE(test::same_bytes(got, oracle_warp(image, which, dx, dy, out, fill)))
        << "case " << k << " perm " << which << " shift " << dx << "," << dy << " " << in << " -> "
        << out;
  }
}

TEST(WarpImage, GridPermutationRecognition) {
  for (int which = 0; which < 8; ++which) {
    EXPECT_TRUE(is_grid_permutation(signed_permutation(which, 3, -2)));
  }
  auto from = [](double a, double b, double c, double d, double e, double f) {
    Eigen::Matrix<double, 2, 3> rows;
    rows << a, b, c, d, e, f;
    return Affine2::from_rows(rows);
  };
  const double h = std::sqrt(0.5);
  EXPECT_FALSE(is_grid_permutation(from(h, h, 0, -h, h, 0)));  // 45 degrees
  EXPECT_FALSE(is_grid_permutation(Affine2::about(Group::parse("C8").linear(1), {3, 3})));
  EXPECT_FALSE(is_grid_permutation(from(1, 0, 0.5, 0, 1, 0)));  // half-pixel shift
  EXPECT_FALSE(is_grid_permutation(from(1, 0, 0, 0, 1, 1e-6)));
  EXPECT_TRUE(is_grid_permutation(from(1, 0, 1e-12, 0, 1, -3)));  // rounding noise
  EXPECT_FALSE(is_grid_permutation(from(2, 0, 0, 0, 1, 0)));      // a scale
  EXPECT_FALSE(is_grid_permutation(from(1, 1, 0, 0, 1, 0)));      // a shear
  EXPECT_FALSE(is_grid_permutation(from(1, 0, 0, 0, 0, 0)));      // singular
  // Singular maps that send both axes onto one: not permutations (both rows use one column).
  EXPECT_FALSE(is_grid_permutation(from(1, 0, 0, 1, 0, 0)));
  EXPECT_FALSE(is_grid_permutation(from(0, 1, 0, 0, 1, 0)));
  EXPECT_FALSE(is_grid_permutation(from(0, -1, 0, 0, 1, 0)));
  EXPECT_FALSE(is_grid_permutation(from(0, 1, 0, 0, -1, 0)));
}

// A non-permutation goes through cv::warpAffine with the requested interpolation.
TEST(WarpImage, OtherMapsInterpolate) {
  const cv::Mat image = test_image({21, 21});
  const Affine2 map = Affine2::about(Group::parse("C8").linear(1), {10, 10});
  for (Interpolation interpolation : {Interpolation::bilinear, Interpolation::nearest}) {
    const cv::Mat got = warp_image(image, map, image.size(), interpolation, 5.0);
    cv::Mat expected;
    cv::warpAffine(image, expected, cv::getRotationMatrix2D({10, 10}, 45.0, 1.0), image.size(),
                   interpolation == Interpolation::nearest ? cv::INTER_NEAREST : cv::INTER_LINEAR,
                   cv::BORDER_CONSTANT, cv::Scalar::all(5));
    cv::Mat diff;
    cv::absdiff(got, expected, diff);
    double worst = 0;
    cv::minMaxLoc(diff.reshape(1), nullptr, &worst);
    EXPECT_LE(worst, 1.0) << to_string(interpolation);
  }
}

TEST(Orbit, RejectsImagesItCannotActOn) {
  EXPECT_THROW(check_actable(cv::Mat()), Error);
  EXPECT_THROW(check_actable(cv::Mat(3, 3, CV_64FC1, cv::Scalar(0))), Error);
  EXPECT_THROW(check_actable(cv::Mat(3, 3, CV_8SC1, cv::Scalar(0))), Error);
  EXPECT_THROW(check_actable(cv::Mat(3, 3, CV_16SC1, cv::Scalar(0))), Error);
  EXPECT_THROW(check_actable(cv::Mat(3, 3, CV_8UC(5), cv::Scalar(0))), Error);
  EXPECT_NO_THROW(check_actable(cv::Mat(3, 3, CV_32FC4, cv::Scalar(0))));
  EXPECT_THROW(Orbit(cv::Mat(), test::make_spec("C4")), Error);
  EXPECT_THROW(Orbit(cv::Mat(2, 2, CV_64FC1, cv::Scalar(0)), test::make_spec("C4")), Error);
  EXPECT_THROW(warp_image(cv::Mat(2, 2, CV_64FC1, cv::Scalar(0)), Affine2(), {2, 2},
                          Interpolation::nearest, 0),
               Error);
}

TEST(Orbit, InterpolationNames) {
  EXPECT_EQ(parse_interpolation("bilinear"), Interpolation::bilinear);
  EXPECT_EQ(parse_interpolation("nearest"), Interpolation::nearest);
  EXPECT_EQ(to_string(Interpolation::nearest), "nearest");
  EXPECT_EQ(to_string(Interpolation::bilinear), "bilinear");
  EXPECT_THROW(parse_interpolation("cubic"), UsageError);
}

TEST(Orbit, ElementsAreKeptAndActOnCanvasAgrees) {
  const cv::Mat image = test_image({9, 5});
  const OrbitSpec spec = test::make_spec("C8", CanvasPolicy::diagonal, 0, true);
  const Orbit orbit(image, spec);
  for (int i = 0; i < orbit.size(); ++i) {
    const cv::Mat& first = orbit.element(i);
    EXPECT_EQ(orbit.element(i).data, first.data);
    EXPECT_TRUE(
        test::same_bytes(first, act_on_canvas(orbit.canvas_image(), spec, orbit.canvas(), i)));
  }
  EXPECT_THROW(orbit.element(8), std::exception);
}

}  // namespace
}  // namespace eq
