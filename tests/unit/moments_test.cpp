// The built-in moments scorer: image_moments against a plain-loop oracle, the fast path
// (turning the moment vector) against the direct computation on each materialized element,
// exact permutation of scores across the orbit, and the documented range.
#include "eq/score/moments.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "eq/error.hpp"
#include "test_support.hpp"

namespace eq {
namespace {

// Plain loop: intensity = sum of channels; doubled centred coordinates; long double sums.
// Floats are quantized as documented: lround(v * 2^24 / max|v|), non-finite as 0.
struct OracleMoments {
  long double mx = 0;
  long double my = 0;
  long double mass = 0;
};

OracleMoments oracle_moments(const cv::Mat& image) {
  const int ch = image.channels();
  double largest = 0;
  if (image.depth() == CV_32F) {
    for (int y = 0; y < image.rows; ++y)
      for (int x = 0; x < image.cols * ch; ++x) {
        const float v = image.ptr<float>(y)[x];
        if (std::isfinite(v))
          largest = std::max(largest, double(std::fabs(v)));
      }
  }
  OracleMoments m;
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      long double v = 0;
      for (int c = 0; c < ch; ++c) {
        const int k = x * ch + c;
        switch (image.depth()) {
          case CV_8U:
            v += image.ptr<unsigned char>(y)[k];
            break;
          case CV_16U:
            v += image.ptr<unsigned short>(y)[k];
            break;
          default: {
            const float f = image.ptr<float>(y)[k];
            if (largest > 0 && std::isfinite(f))
              v += std::lround(double(f) * (16777216.0 / largest));
          }
        }
      }
      m.mass += v;
      m.mx += v * (2.0L * x - (image.cols - 1));
      m.my += v * (2.0L * y - (image.rows - 1));
    }
  }
  return m;
}

TEST(Moments, ImageMomentsMatchThePlainLoop) {
  for (cv::Size size : test::small_sizes()) {
    for (int type : {CV_8UC1, CV_8UC3, CV_8UC4, CV_16UC1, CV_16UC4, CV_32FC1, CV_32FC3}) {
      const cv::Mat image = test::random_image(size, type, unsigned(size.area() * 7 + type));
      const Moments got = image_moments(image);
      const OracleMoments want = oracle_moments(image);
      EXPECT_EQ(got.mass, double(want.mass)) << size << " type " << type;
      EXPECT_EQ(got.first.x(), double(want.mx)) << size << " type " << type;
      EXPECT_EQ(got.first.y(), double(want.my)) << size << " type " << type;
    }
  }
  EXPECT_THROW(image_moments(cv::Mat(2, 2, CV_64FC1, cv::Scalar(1))), Error);
  // A dot right of the centre of a 5x5 image: x = 4, d = 2*4 - 4 = 4.
  cv::Mat dot(5, 5, CV_8UC1, cv::Scalar(0));
  dot.at<unsigned char>(2, 4) = 10;
  EXPECT_EQ(image_moments(dot).first, Eigen::Vector2d(40, 0));
  EXPECT_EQ(image_moments(dot).mass, 10.0);
}

TEST(Moments, DirectionIsUpTurnedByHalfTheMirrorSpacing) {
  for (int n = 1; n <= 12; ++n) {
    EXPECT_EQ(moments_direction(Group(false, n)), Eigen::Vector2d(0, -1));
    // Up (0, -1) turned CCW as displayed by pi/(2N): R(t) (0, -1) = (-sin t, -cos t).
    const double t = std::numbers::pi / (2.0 * n);
    const Eigen::Vector2d u = moments_direction(Group(true, n));
    EXPECT_NEAR(u.x(), -std::sin(t), 1e-15);
    EXPECT_NEAR(u.y(), -std::cos(t), 1e-15);
  }
  EXPECT_NEAR(moments_direction(Group(true, 1)).x(), -1.0, 1e-15);  // D1: left
}

// The score by the header's definition, from the centroid: its offset from the canvas centre
// along u, in canvas widths (an independent formula).
double centroid_score(const cv::Mat& element, const Eigen::Vector2d& u) {
  const OracleMoments m = oracle_moments(element);
  if (m.mass <= 0)
    return 0.0;
  const double cx = double(m.mx / m.mass) / 2.0;  // centroid - centre, in pixels
  const double cy = double(m.my / m.mass) / 2.0;
  return (u.x() * cx + u.y() * cy) / element.cols;
}

// The fast path equals the direct computation on each materialized element, bit for bit, and
// both equal the centroid formula.
TEST(Moments, FastPathEqualsDirectComputation) {
  for (cv::Size size : test::small_sizes()) {
    for (int type : {CV_8UC3, CV_16UC1, CV_32FC1, CV_32FC4}) {
      // Non-negative intensities (a centroid of mixed-sign mass is meaningless).
      cv::Mat image = cv::abs(test::random_image(size, type, unsigned(size.area() + 31 * type)));
      for (const char* group : {"C2", "C4", "D4", "D1", "D2", "C8", "D8"}) {
        for (CanvasPolicy policy :
             {CanvasPolicy::square, CanvasPolicy::keep, CanvasPolicy::diagonal}) {
          const OrbitSpec spec = test::make_spec(group, policy);
          const Orbit orbit(image, spec);
          MomentsScorer scorer;
          const std::vector<double> scores = scorer.score(orbit);
          ASSERT_EQ(scores.size(), std::size_t(orbit.size()));
          const Eigen::Vector2d u = moments_direction(spec.group);
          for (int i = 0; i < orbit.size(); ++i) {
            SCOPED_TRACE(std::string(group) + " " + to_string(policy) + " element " +
                         std::to_string(i) + " type " + std::to_string(type));
            // Direct: the element image as an input of its own, scored as the identity.
            OrbitSpec alone = spec;
            alone.canvas = CanvasPolicy::keep;
            alone.disk_mask = false;
            const Orbit single(orbit.element(i), alone);
            const double direct = MomentsScorer().score(single)[0];
            if (orbit.geometry(i).exact) {
              EXPECT_EQ(scores[std::size_t(i)], direct);
            }
            const double want = centroid_score(orbit.element(i), u);
            EXPECT_NEAR(scores[std::size_t(i)], want, 1e-12 * std::max(1.0, std::abs(want)));
          }
        }
      }
    }
  }
}

// Scores of g . I (made by the oracle) are the scores of I permuted: s_i(g.I) = s_{i*g}(I),
// exactly, for 8-bit, 16-bit, float and 4-channel images.
TEST(Moments, ScoresOfTurnedImagesArePermutedExactly) {
  std::vector<cv::Mat> images;
  for (cv::Size size : test::small_sizes()) {
    const cv::Mat rgb = test::have_skimage() ? test::photo_sized("chelsea.png", size)
                                             : test::random_image(size, CV_8UC3, 3);
    images.push_back(rgb);
    images.push_back(test::to_u16(rgb));
    images.push_back(test::to_f32(rgb));
    images.push_back(test::with_height(test::to_f32(rgb), test::random_image(size, CV_8UC1, 8)));
    cv::Mat weird;  // floats of mixed sign and tiny magnitude
    test::random_image(size, CV_32FC2, 9).convertTo(weird, CV_32F, 1e-30);
    images.push_back(weird);
  }
  for (const cv::Mat& image : images) {
    for (const char* name : {"C2", "C4", "D4", "D1", "D2"}) {
      const OrbitSpec spec = test::make_spec(name);
      const Group& g = spec.group;
      const std::vector<double> base = MomentsScorer().score(Orbit(image, spec));
      for (int e = 0; e < g.order(); ++e) {
        const cv::Mat turned = test::oracle_exact(image, g, e);
        const std::vector<double> scores = MomentsScorer().score(Orbit(turned, spec));
        for (int i = 0; i < g.order(); ++i) {
          EXPECT_EQ(scores[std::size_t(i)], base[std::size_t(g.compose(i, e))])
              << name << " g=" << e << " i=" << i << " " << image.size() << " type "
              << image.type();
        }
      }
    }
  }
}

// Scores lie in [-1, 1], also for light in a corner (the worst case) and every group.
TEST(Moments, ScoresLieInTheUnitInterval) {
  for (cv::Size size : {cv::Size(2, 2), cv::Size(5, 5), cv::Size(64, 64), cv::Size(9, 4)}) {
    for (cv::Point corner :
         {cv::Point(0, 0), cv::Point(size.width - 1, 0), cv::Point(0, size.height - 1),
          cv::Point(size.width - 1, size.height - 1)}) {
      cv::Mat image(size, CV_8UC1, cv::Scalar(0));
      image.at<unsigned char>(corner) = 255;
      for (const char* group : {"C2", "C4", "C8", "D1", "D2", "D4", "D8", "C12"}) {
        for (CanvasPolicy policy :
             {CanvasPolicy::square, CanvasPolicy::keep, CanvasPolicy::diagonal}) {
          const std::vector<double> scores =
              MomentsScorer().score(Orbit(image, test::make_spec(group, policy)));
          for (std::size_t i = 0; i < scores.size(); ++i) {
            EXPECT_GE(scores[i], -1.0) << group << " " << size << " " << corner << " " << i;
            EXPECT_LE(scores[i], 1.0) << group << " " << size << " " << corner << " " << i;
          }
        }
      }
    }
  }
}

TEST(Moments, DarkImagesScoreZero) {
  for (int type : {CV_8UC1, CV_16UC3, CV_32FC1}) {
    const cv::Mat dark(5, 7, type, cv::Scalar::all(0));
    for (double s : MomentsScorer().score(Orbit(dark, test::make_spec("D4"))))
      EXPECT_EQ(s, 0.0);
  }
  cv::Mat nan(3, 3, CV_32FC1, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  for (double s : MomentsScorer().score(Orbit(nan, test::make_spec("C4"))))
    EXPECT_EQ(s, 0.0);
}

// Float quantization depends on the image's largest magnitude only, which every element
// shares, so a float copy scores like the 8-bit image to ~2^-24 (exact elements).
TEST(Moments, FloatScoresTrackIntegerScores) {
  const cv::Mat rgb = test::have_skimage() ? test::photo_sized("coffee.png", {40, 30})
                                           : test::random_image({40, 30}, CV_8UC3, 2);
  for (const char* group : {"C4", "D4", "C8"}) {
    const OrbitSpec spec = test::make_spec(group);
    const auto a = MomentsScorer().score(Orbit(rgb, spec));
    const auto b = MomentsScorer().score(Orbit(test::to_f32(rgb), spec));
    for (std::size_t i = 0; i < a.size(); ++i) {
      // Exact elements: quantization only. Interpolated ones: 8-bit rounding of the warp, too.
      const double tolerance = spec.group.quarter_turn(int(i)) ? 1e-6 : 1e-4;
      EXPECT_NEAR(a[i], b[i], tolerance) << group << " " << i;
    }
  }
}

// With u halfway between mirror axes no two elements of D<N> tie for a generic image.
TEST(Moments, DihedralScoresDoNotTieGenerically) {
  for (int n : {1, 2, 4}) {
    for (unsigned seed = 0; seed < 20; ++seed) {
      const cv::Mat image = test::random_image({9, 9}, CV_8UC1, seed);
      auto scores = MomentsScorer().score(Orbit(image, test::make_spec("D" + std::to_string(n))));
      std::sort(scores.begin(), scores.end());
      for (std::size_t i = 1; i < scores.size(); ++i)
        EXPECT_GT(scores[i] - scores[i - 1], 1e-9);
    }
  }
}

}  // namespace
}  // namespace eq
