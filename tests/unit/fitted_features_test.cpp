// The fitted scorer's features (lib/eq/score/features.hpp): exactness of the permutation that
// gives the features of exact orbit elements, proven against features recomputed from images
// turned by the test oracle (test_support.hpp), and the blocks against plain-loop oracles.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>

#include "eq/io/frame.hpp"
#include "eq/score/features.hpp"
#include "test_support.hpp"

namespace eq {
namespace {

// True when both vectors hold the same doubles, bit for bit (no tolerance).
bool bitwise_equal(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  if (a.size() != b.size())
    return false;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    if (std::memcmp(&a[i], &b[i], sizeof(double)) != 0)
      return false;
  }
  return true;
}

std::vector<cv::Mat> test_images() {
  std::vector<cv::Mat> images;
  for (const cv::Size size : test::odd_sizes()) {
    images.push_back(test::photo_sized(test::photo_names().front(), size));
    images.push_back(test::random_image(size, CV_8UC1, 7));
  }
  const cv::Size small(31, 17);
  const cv::Mat rgb = test::photo_sized(test::photo_names().back(), small);
  images.push_back(test::to_u16(rgb));
  images.push_back(test::to_f32(rgb));
  images.push_back(test::random_image(small, CV_8UC4, 3));
  images.push_back(test::random_image(small, CV_32FC3, 5));
  return images;
}

// Permuted features of every exact element equal the features of the oracle's g . I, bit for
// bit: for every exact group, square canvases, feature layouts with fine orientation bins.
TEST(FittedFeatures, PermutedFeaturesEqualRecomputedFeaturesExactly) {
  ASSERT_TRUE(test::have_skimage());
  const std::vector<FeatureSpec> specs = {{12, 4, 8}, {5, 3, 16}, {0, 2, 24}, {7, 0, 8}};
  for (const std::string group_name : {"C4", "D4", "C2", "D1", "D2"}) {
    const OrbitSpec spec = test::make_spec(group_name);
    for (const cv::Mat& image : test_images()) {
      const Orbit orbit(image, spec);
      for (const FeatureSpec& features : specs) {
        const Eigen::MatrixXd rows = orbit_features(orbit, features);
        for (int i = 0; i < orbit.size(); ++i) {
          const cv::Mat turned = test::oracle_exact(image, spec.group, i);
          const Eigen::VectorXd recomputed = image_features(turned, features);
          EXPECT_TRUE(bitwise_equal(rows.row(i).transpose(), recomputed))
              << group_name << " element " << i << " of a " << image.cols << "x" << image.rows
              << " " << io::describe_type(image) << " image, features " << features.thumbnail << "/"
              << features.cells << "/" << features.orientations;
        }
      }
    }
  }
}

// On a non-square keep canvas the half turn and the mirrors are permuted; quarter turns crop and
// are computed from their images. Either way each row is the features of g . I.
TEST(FittedFeatures, KeepCanvasRowsAreTheFeaturesOfTheElements) {
  const OrbitSpec spec = test::make_spec("D4", CanvasPolicy::keep);
  const cv::Mat image = test::photo_sized(test::photo_names().front(), cv::Size(40, 26));
  const Orbit orbit(image, spec);
  const FeatureSpec features{6, 3, 16};
  const Eigen::MatrixXd rows = orbit_features(orbit, features);
  for (int i = 0; i < orbit.size(); ++i) {
    EXPECT_TRUE(bitwise_equal(rows.row(i).transpose(), image_features(orbit.element(i), features)))
        << "element " << i;
  }
}

// An inexact group (C8) computes every element from its interpolated image.
TEST(FittedFeatures, InexactElementsAreComputedFromTheirImages) {
  const OrbitSpec spec = test::make_spec("C8", CanvasPolicy::diagonal);
  const cv::Mat image = test::photo_sized(test::photo_names().front(), cv::Size(30, 20));
  const Orbit orbit(image, spec);
  const FeatureSpec features;
  const Eigen::MatrixXd rows = orbit_features(orbit, features);
  for (int i = 0; i < orbit.size(); ++i) {
    EXPECT_TRUE(bitwise_equal(rows.row(i).transpose(), image_features(orbit.element(i), features)))
        << "element " << i;
  }
  // The eight elements differ: the rows are not one row repeated.
  EXPECT_GT((rows.row(1) - rows.row(0)).norm(), 1e-3);
}

// The thumbnail: a plain double loop over fractional overlaps, standardized.
TEST(FittedFeatures, ThumbnailIsTheStandardizedAreaAverage) {
  for (const cv::Size size : {cv::Size(3, 5), cv::Size(28, 28), cv::Size(17, 9), cv::Size(1, 1)}) {
    const cv::Mat image = test::random_image(size, CV_8UC3, 11);
    for (int t : {1, 2, 4, 5, 12}) {
      std::vector<double> oracle(static_cast<std::size_t>(t * t), 0.0);
      for (int y = 0; y < size.height; ++y) {
        for (int x = 0; x < size.width; ++x) {
          const cv::Vec3b p = image.at<cv::Vec3b>(y, x);
          const double v = double(p[0]) + p[1] + p[2];
          for (int j = 0; j < t; ++j) {
            for (int i = 0; i < t; ++i) {
              const double cw = double(size.width) / t;
              const double ch = double(size.height) / t;
              const double ox =
                  std::max(0.0, std::min(x + 1.0, (i + 1) * cw) - std::max(double(x), i * cw));
              const double oy =
                  std::max(0.0, std::min(y + 1.0, (j + 1) * ch) - std::max(double(y), j * ch));
              oracle[static_cast<std::size_t>(j * t + i)] += v * ox * oy / (cw * ch);
            }
          }
        }
      }
      double mean = 0.0;
      for (double v : oracle)
        mean += v / double(oracle.size());
      double var = 0.0;
      for (double v : oracle)
        var += (v - mean) * (v - mean) / double(oracle.size());
      const Eigen::VectorXd f = image_features(image, {t, 0, 8});
      ASSERT_EQ(f.size(), t * t);
      for (int k = 0; k < t * t; ++k) {
        const double want =
            var > 1e-18 ? (oracle[static_cast<std::size_t>(k)] - mean) / std::sqrt(var) : 0.0;
        EXPECT_NEAR(f[k], want, 1e-9) << size << " T=" << t << " cell " << k;
      }
    }
  }
}

// The orientation histogram of 3x + y (no gradient on a bin boundary): binned by atan2 here.
TEST(FittedFeatures, OrientationHistogramBinsByDisplayedDirection) {
  const cv::Size size(20, 20);
  cv::Mat image(size, CV_8UC1);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      image.at<unsigned char>(y, x) = static_cast<unsigned char>(3 * x + y);
  for (int bins : {8, 16, 32}) {
    std::vector<double> counts(static_cast<std::size_t>(bins), 0.0);
    auto at = [&](int x, int y) {
      return double(image.at<unsigned char>(std::clamp(y, 0, size.height - 1),
                                            std::clamp(x, 0, size.width - 1)));
    };
    double total = 0.0;
    for (int y = 0; y < size.height; ++y) {
      for (int x = 0; x < size.width; ++x) {
        const double gx = at(x + 1, y) - at(x - 1, y);
        const double gy = at(x, y + 1) - at(x, y - 1);
        double phi = std::atan2(-gy, gx);
        if (phi < 0)
          phi += 2 * std::numbers::pi;
        const int bin = static_cast<int>(std::floor(phi / (2 * std::numbers::pi / bins)));
        counts[static_cast<std::size_t>(bin)] += std::abs(gx) + std::abs(gy);
        total += std::abs(gx) + std::abs(gy);
      }
    }
    const Eigen::VectorXd f = image_features(image, {0, 1, bins});
    ASSERT_EQ(f.size(), bins);
    for (int b = 0; b < bins; ++b) {
      EXPECT_NEAR(f[b], std::sqrt(counts[static_cast<std::size_t>(b)] / total * bins), 1e-12)
          << "bins " << bins << " bin " << b;
    }
  }
}

// Gradients on an axis or a diagonal count half in each neighbouring bin.
TEST(FittedFeatures, BoundaryGradientsAreSplitBetweenTwoBins) {
  const cv::Size size(9, 9);
  struct Case {
    int ax, ay;             // the image is ax * x + ay * y
    std::vector<int> bins;  // the two bins (of 8) that share every gradient
  };
  // Display-up direction of the gradient: +x is 0, y down means +y is 270 degrees. Values stay
  // within 16..240 (no wrap-around).
  for (const Case& c : {Case{1, 0, {7, 0}}, Case{0, 1, {5, 6}}, Case{1, 1, {6, 7}},
                        Case{-1, 0, {3, 4}}, Case{0, -1, {1, 2}}, Case{-1, -1, {2, 3}}}) {
    cv::Mat image(size, CV_8UC1);
    for (int y = 0; y < size.height; ++y)
      for (int x = 0; x < size.width; ++x)
        image.at<unsigned char>(y, x) = static_cast<unsigned char>(128 + 7 * (c.ax * x + c.ay * y));
    const Eigen::VectorXd f = image_features(image, {0, 1, 8});
    for (int b = 0; b < 8; ++b) {
      const bool shared = b == c.bins[0] || b == c.bins[1];
      EXPECT_NEAR(f[b], shared ? 2.0 : 0.0, 1e-12) << c.ax << "x + " << c.ay << "y, bin " << b;
    }
  }
}

TEST(FittedFeatures, FlatImagesGiveZeros) {
  const cv::Mat flat(7, 5, CV_8UC3, cv::Scalar(9, 9, 9));
  const Eigen::VectorXd f = image_features(flat, {4, 2, 8});
  EXPECT_EQ(f.size(), 16 + 32);
  EXPECT_EQ(f.cwiseAbs().maxCoeff(), 0.0);
}

TEST(FittedFeatures, GreyLevelsLeaveAlphaOut) {
  cv::Mat rgba(1, 1, CV_8UC4, cv::Scalar(1, 2, 3, 200));
  EXPECT_EQ(grey_levels(rgba).at<int>(0, 0), 6);
  cv::Mat ga(1, 1, CV_16UC2, cv::Scalar(1000, 7));
  EXPECT_EQ(grey_levels(ga).at<int>(0, 0), 1000);
  cv::Mat f(1, 2, CV_32FC1);
  f.at<float>(0, 0) = -0.5f;
  f.at<float>(0, 1) = 0.25f;
  EXPECT_EQ(grey_levels(f).at<int>(0, 0), -65535);
  EXPECT_EQ(grey_levels(f).at<int>(0, 1), 32768);
}

TEST(FittedFeatures, SpecsAreValidated) {
  EXPECT_EQ(test::error_of([] {
              FeatureSpec{0, 0, 8}.validate();
            }),
            "the thumbnail size and the orientation cells cannot both be 0");
  EXPECT_EQ(test::error_of([] {
              FeatureSpec{12, 4, 12}.validate();
            }),
            "the number of orientation bins must be a multiple of 8 in [8, 64], not 12");
  EXPECT_EQ(test::error_of([] {
              FeatureSpec{65, 4, 8}.validate();
            }),
            "the thumbnail size must be in [0, 64], not 65");
  EXPECT_EQ(test::error_of([] {
              FeatureSpec{12, -1, 8}.validate();
            }),
            "the number of orientation cells must be in [0, 64], not -1");
  EXPECT_EQ(test::error_of([] { FeatureSpec{12, 0, 3}.validate(); }), "(no error)");
}

}  // namespace
}  // namespace eq
