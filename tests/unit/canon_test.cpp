// Selection and the tie rule (conventions section 3) on symmetric images, with the orbit made
// by the oracle, and compare_pixels against a plain numeric comparison.
#include "eq/canon.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

#include "eq/error.hpp"
#include "eq/score/moments.hpp"
#include "test_support.hpp"

namespace eq {
namespace {

// Lexicographic order of the values (row-major, channels interleaved) as numbers of the type;
// floats by the IEEE total order (so -0 < +0 and every bit pattern has one place).
template <typename T>
int oracle_compare_typed(const cv::Mat& a, const cv::Mat& b) {
  for (int y = 0; y < a.rows; ++y) {
    for (int i = 0; i < a.cols * a.channels(); ++i) {
      const T x = a.ptr<T>(y)[i];
      const T z = b.ptr<T>(y)[i];
      if constexpr (std::is_same_v<T, float>) {
        auto key = [](float f) {
          const auto bits = std::bit_cast<std::int32_t>(f);
          return bits < 0 ? -(bits & 0x7fffffff) - 1 : bits;
        };
        if (key(x) != key(z))
          return key(x) < key(z) ? -1 : 1;
      } else {
        if (x != z)
          return x < z ? -1 : 1;
      }
    }
  }
  return 0;
}

int oracle_compare(const cv::Mat& a, const cv::Mat& b) {
  switch (a.depth()) {
    case CV_8U:
      return oracle_compare_typed<unsigned char>(a, b);
    case CV_16U:
      return oracle_compare_typed<unsigned short>(a, b);
    default:
      return oracle_compare_typed<float>(a, b);
  }
}

int sign(int v) {
  return (v > 0) - (v < 0);
}

TEST(ComparePixels, IsNumericLexicographicOrder) {
  for (int type : {CV_8UC1, CV_8UC3, CV_16UC1, CV_16UC4, CV_32FC1, CV_32FC3}) {
    for (unsigned seed = 0; seed < 30; ++seed) {
      cv::Mat a = test::random_image({3, 2}, type, seed);
      cv::Mat b = a.clone();
      // Change one value so that the order is decided there (or nowhere, seed % 5 == 0).
      if (seed % 5 != 0) {
        const cv::Mat other = test::random_image({3, 2}, type, seed + 1000);
        const int row = int(seed % 2);
        const std::size_t at = (seed * 7) % std::size_t(3 * a.channels());
        std::memcpy(b.ptr(row) + at * a.elemSize1(), other.ptr(row) + at * a.elemSize1(),
                    a.elemSize1());
      }
      EXPECT_EQ(sign(compare_pixels(a, b)), oracle_compare(a, b))
          << "type " << type << " seed " << seed;
      EXPECT_EQ(sign(compare_pixels(b, a)), -oracle_compare(a, b));
      EXPECT_EQ(compare_pixels(a, a), 0);
    }
  }
  EXPECT_THROW(compare_pixels(cv::Mat(2, 2, CV_8UC1), cv::Mat(2, 2, CV_8UC3)), Error);
  EXPECT_THROW(compare_pixels(cv::Mat(2, 2, CV_8UC1), cv::Mat(2, 3, CV_8UC1)), Error);
}

// 16-bit values are compared as numbers, not as little-endian bytes: 1 < 256 although the first
// byte of 1 (0x01) is larger than that of 256 (0x00).
TEST(ComparePixels, SixteenBitIsNumericNotBytes) {
  const cv::Mat one(1, 1, CV_16UC1, cv::Scalar(1));
  const cv::Mat big(1, 1, CV_16UC1, cv::Scalar(256));
  EXPECT_LT(compare_pixels(one, big), 0);
  EXPECT_GT(compare_pixels(big, one), 0);
}

TEST(ComparePixels, FloatsHaveATotalOrder) {
  const float values[] = {
      -std::numeric_limits<float>::infinity(), -2.5f, -1e-30f, -0.0f, 0.0f, 1e-30f, 1.0f, 3.0e38f,
      std::numeric_limits<float>::infinity()};
  for (float x : values) {
    for (float z : values) {
      const cv::Mat a(1, 1, CV_32FC1, cv::Scalar(x));
      const cv::Mat b(1, 1, CV_32FC1, cv::Scalar(z));
      EXPECT_EQ(sign(compare_pixels(a, b)), oracle_compare(a, b)) << x << " vs " << z;
      if (std::bit_cast<std::uint32_t>(x) != std::bit_cast<std::uint32_t>(z)) {
        EXPECT_NE(compare_pixels(a, b), 0) << x << " vs " << z;  // distinct bytes, distinct place
      }
    }
  }
}

std::vector<double> moments_scores(const Orbit& orbit) {
  return MomentsScorer().score(orbit);
}

void expect_all_tied_and_invariant(const cv::Mat& image, const std::string& group_name) {
  SCOPED_TRACE(group_name + " on " + std::to_string(image.cols) + "x" + std::to_string(image.rows));
  const OrbitSpec spec = test::make_spec(group_name);
  const Orbit orbit(image, spec);
  const std::vector<double> scores = moments_scores(orbit);
  for (double s : scores)
    EXPECT_EQ(s, scores[0]);
  const test::Canonical c = test::canon(image, spec);
  if (spec.group.order() > 1) {
    EXPECT_TRUE(c.record.ambiguous);
    ASSERT_TRUE(c.record.margin.has_value());
    EXPECT_EQ(*c.record.margin, 0.0);
  }
  // The winner is a lexicographically smallest element image (by the oracle order).
  for (int i = 0; i < orbit.size(); ++i)
    EXPECT_LE(oracle_compare(c.image, orbit.element(i)), 0);
  for (int g = 0; g < spec.group.order(); ++g) {
    const cv::Mat turned = test::oracle_exact(image, spec.group, g);
    const test::Canonical cg = test::canon(turned, spec);
    EXPECT_TRUE(test::same_bytes(cg.image, c.image)) << "g = " << g;
  }
}

cv::Mat plus_sign(int side) {
  cv::Mat m(side, side, CV_8UC1, cv::Scalar(10));
  m.row(side / 2).setTo(200);
  m.col(side / 2).setTo(200);
  return m;
}

cv::Mat checkerboard(int side) {
  cv::Mat m(side, side, CV_8UC3);
  for (int y = 0; y < side; ++y)
    for (int x = 0; x < side; ++x)
      m.at<cv::Vec3b>(y, x) = (x + y) % 2 ? cv::Vec3b(250, 5, 9) : cv::Vec3b(3, 4, 5);
  return m;
}

// Centrally symmetric (I(c + v) = I(c - v)) but not 4-fold: a random half mirrored through c.
cv::Mat centrally_symmetric(cv::Size size, int type, unsigned seed) {
  cv::Mat m = test::random_image(size, type, seed);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      const int yy = size.height - 1 - y;
      const int xx = size.width - 1 - x;
      if (y * size.width + x > yy * size.width + xx)
        std::memcpy(m.ptr(y, x), m.ptr(yy, xx), m.elemSize());
    }
  return m;
}

// A D4-symmetric image: the average pattern of a random image over its D4 orbit (as the max).
cv::Mat d4_symmetric(int side, unsigned seed) {
  const cv::Mat r = test::random_image({side, side}, CV_8UC1, seed);
  cv::Mat m = r.clone();
  for (int i = 1; i < 8; ++i)
    cv::max(m, test::oracle_exact(r, Group::parse("D4"), i), m);
  return m;
}

TEST(TieRule, SymmetricImagesTieAndStayInvariant) {
  for (const char* group : {"C2", "C4", "D4", "D2", "D1"}) {
    expect_all_tied_and_invariant(cv::Mat(1, 1, CV_8UC3, cv::Scalar(9, 8, 7)), group);
    expect_all_tied_and_invariant(cv::Mat(6, 4, CV_8UC1, cv::Scalar(77)),
                                  group);  // uniform, padded
    expect_all_tied_and_invariant(cv::Mat(5, 5, CV_16UC1, cv::Scalar(0)), group);  // no mass at all
    expect_all_tied_and_invariant(plus_sign(7), group);
    expect_all_tied_and_invariant(checkerboard(9), group);
    expect_all_tied_and_invariant(d4_symmetric(8, 1), group);
    expect_all_tied_and_invariant(d4_symmetric(11, 2), group);
    expect_all_tied_and_invariant(test::to_f32(d4_symmetric(5, 3)), group);
  }
  // Only 2-fold symmetric: all C2 and C4 scores tie (the first moment vanishes), the orbit
  // holds two different images, and the canonical image is still invariant.
  for (int type : {CV_8UC3, CV_16UC1, CV_32FC1}) {
    for (unsigned seed = 0; seed < 5; ++seed) {
      const cv::Mat sym = cv::abs(centrally_symmetric({7, 7}, type, seed));
      expect_all_tied_and_invariant(sym, "C2");
      expect_all_tied_and_invariant(sym, "C4");
      expect_all_tied_and_invariant(centrally_symmetric({8, 8}, type, seed + 50), "C4");
      expect_all_tied_and_invariant(cv::abs(centrally_symmetric({5, 3}, type, seed)), "C4");
    }
  }
}

// Two different tied candidates: the lexicographically smaller image wins, at its lowest index.
TEST(TieRule, LexicographicallySmallestTiedCandidateWins) {
  // Centrally symmetric: the first moment is zero, all four C4 scores tie at 0.
  // rot90 of [[1,0,0],[0,5,0],[0,0,1]] is [[0,0,1],[0,5,0],[1,0,0]]: first byte 0 < 1.
  cv::Mat a(3, 3, CV_8UC1, cv::Scalar(0));
  a.at<unsigned char>(0, 0) = 1;
  a.at<unsigned char>(1, 1) = 5;
  a.at<unsigned char>(2, 2) = 1;
  const test::Canonical c = test::canon(a, test::make_spec("C4"));
  EXPECT_EQ(c.record.element, 1);  // elements 1 and 3 give the same image; 1 is lower
  EXPECT_TRUE(c.record.ambiguous);
  EXPECT_EQ(c.image.at<unsigned char>(0, 2), 1);
  EXPECT_EQ(c.image.at<unsigned char>(0, 0), 0);
  // Its rotation canonicalizes to the same image, at element 0.
  const test::Canonical turned = test::canon(c.image, test::make_spec("C4"));
  EXPECT_EQ(turned.record.element, 0);
  EXPECT_TRUE(test::same_bytes(turned.image, c.image));
}

// select_element with given scores: only candidates within the tolerance of the best compete,
// and among them the smallest image wins, whatever its score.
TEST(TieRule, OnlyCandidatesWithinTheToleranceCompete) {
  const cv::Mat image = test::have_skimage() ? test::photo_sized("camera.png", {6, 6})
                                             : test::random_image({6, 6}, CV_8UC1, 4);
  const Orbit orbit(image, test::make_spec("D4"));
  // The oracle's order of the eight element images.
  std::vector<int> order(8);
  for (int i = 0; i < 8; ++i)
    order[std::size_t(i)] = i;
  std::stable_sort(order.begin(), order.end(), [&](int x, int y) {
    return oracle_compare(orbit.element(x), orbit.element(y)) < 0;
  });
  for (int trial = 0; trial < 64; ++trial) {
    std::vector<double> scores(8, 0.0);
    std::vector<int> tied;
    for (int i = 0; i < 8; ++i) {
      const bool in = ((trial >> (i % 6)) & 1) != 0 || i == trial % 8;
      // Tied candidates within 1e-10 of the best; the others clearly below.
      scores[std::size_t(i)] = in ? 0.5 - 1e-10 * ((i * 7) % 3) : 0.1 * (i % 4);
      if (in)
        tied.push_back(i);
    }
    int expected = -1;
    for (int i : order) {
      if (std::find(tied.begin(), tied.end(), i) != tied.end()) {
        expected = i;
        break;
      }
    }
    const Selection s = select_element(orbit, scores, kDefaultTieTolerance);
    EXPECT_EQ(s.tied, tied) << "trial " << trial;
    EXPECT_EQ(s.element, expected) << "trial " << trial;
    EXPECT_EQ(s.ambiguous, tied.size() > 1);
  }
  // Outside the tolerance: the argmax wins even when its image is larger.
  std::vector<double> scores(8, 0.0);
  const int largest_image = order.back();
  scores[std::size_t(largest_image)] = 0.5;
  scores[std::size_t(order.front())] = 0.5 - 2e-9;
  const Selection s = select_element(orbit, scores, kDefaultTieTolerance);
  EXPECT_EQ(s.element, largest_image);
  EXPECT_FALSE(s.ambiguous);
  ASSERT_TRUE(s.margin);
  EXPECT_NEAR(*s.margin, 2e-9, 1e-15);
  // A wider tolerance ties them.
  EXPECT_EQ(select_element(orbit, scores, 1e-6).element, order.front());
}

TEST(Selection, MarginAndAmbiguity) {
  const cv::Mat image = test::random_image({5, 5}, CV_8UC1, 12);
  const Orbit orbit(image, test::make_spec("C4"));
  Selection s = select_element(orbit, {0.1, 0.7, 0.3, -0.2}, kDefaultTieTolerance);
  EXPECT_EQ(s.element, 1);
  EXPECT_NEAR(*s.margin, 0.4, 1e-15);
  EXPECT_FALSE(s.ambiguous);
  EXPECT_EQ(s.tied, std::vector<int>{1});
  s = select_element(orbit, {0.7, 0.7, 0.3, -0.2}, kDefaultTieTolerance);
  EXPECT_EQ(*s.margin, 0.0);
  EXPECT_TRUE(s.ambiguous);
  EXPECT_EQ(s.tied, (std::vector<int>{0, 1}));
  // One element: no runner-up, no margin, never ambiguous.
  const Orbit one(image, test::make_spec("C1"));
  s = select_element(one, {0.3}, kDefaultTieTolerance);
  EXPECT_EQ(s.element, 0);
  EXPECT_FALSE(s.margin.has_value());
  EXPECT_FALSE(s.ambiguous);
  // Bad score vectors.
  EXPECT_THROW(select_element(orbit, {0.1, 0.2}, kDefaultTieTolerance), Error);
  EXPECT_THROW(select_element(orbit, {0.1, 0.2, std::nan(""), 0.3}, kDefaultTieTolerance), Error);
  EXPECT_THROW(select_element(orbit, {0.1, 0.2, INFINITY, 0.3}, kDefaultTieTolerance), Error);
}

TEST(Canonicalize, RecordHoldsSelectionAndGeometry) {
  const cv::Mat image = test::have_skimage() ? test::photo_sized("coffee.png", {13, 8})
                                             : test::random_image({13, 8}, CV_8UC3, 4);
  const OrbitSpec spec = test::make_spec("D4");
  const Orbit orbit(image, spec);
  const std::vector<double> scores = moments_scores(orbit);
  const TransformRecord r = canonicalize(orbit, scores, "moments", 1e-7);
  const Selection s = select_element(orbit, scores, 1e-7);
  EXPECT_EQ(r.element, s.element);
  EXPECT_EQ(r.scores, scores);
  EXPECT_EQ(r.margin, s.margin);
  EXPECT_EQ(r.ambiguous, s.ambiguous);
  EXPECT_EQ(r.tie_tolerance, 1e-7);
  EXPECT_EQ(r.scorer, "moments");
  EXPECT_EQ(r.input_size, image.size());
  EXPECT_EQ(r.canonical_size, cv::Size(13, 13));
  EXPECT_EQ(r.to_canonical.distance(orbit.geometry(r.element).to_element), 0.0);
  EXPECT_EQ(r.g_est(), spec.group.inverse(r.element));
  const int best = int(std::max_element(scores.begin(), scores.end()) - scores.begin());
  EXPECT_EQ(r.element, best);
}

// -0.0 and +0.0 are different bytes: with every score tied (no mass), the canonical image of a
// float image must still be the same bytes across the orbit.
TEST(TieRule, SignedZerosStayInvariant) {
  cv::Mat image(3, 3, CV_32FC1, cv::Scalar(0.0f));
  image.at<float>(0, 1) = -0.0f;
  image.at<float>(2, 2) = -0.0f;
  expect_all_tied_and_invariant(image, "C4");
  expect_all_tied_and_invariant(image, "D4");
}

}  // namespace
}  // namespace eq
