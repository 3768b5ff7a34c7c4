#include "eq/check/statistics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace eq::check {
namespace {

const double kNan = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

TEST(CheckStatistics, PercentilesInterpolateLikeNumpy) {
  // numpy.percentile([1, 2, 3, 4], 95) == 3.85; ([3, 1, 2], 50) == 2.
  EXPECT_DOUBLE_EQ(percentile({1, 2, 3, 4}, 95), 3.85);
  EXPECT_DOUBLE_EQ(percentile({3, 1, 2}, 50), 2.0);
  EXPECT_DOUBLE_EQ(percentile({1, 2, 3, 4}, 0), 1.0);
  EXPECT_DOUBLE_EQ(percentile({1, 2, 3, 4}, 100), 4.0);
  EXPECT_DOUBLE_EQ(percentile({7}, 95), 7.0);
  EXPECT_TRUE(std::isnan(percentile({}, 95)));
}

TEST(CheckStatistics, PercentilesTreatNanAsInfinitelyFar) {
  EXPECT_EQ(percentile({kNan, kNan}, 95), kInf);
  EXPECT_DOUBLE_EQ(percentile({kNan, 0, 0, 0, 0}, 50), 0.0);
}

TEST(CheckStatistics, WithinIsInclusiveAndNanNeverPasses) {
  EXPECT_TRUE(within(1.0, 1.0));
  EXPECT_TRUE(within(0.0, 0.0));
  EXPECT_FALSE(within(1.0 + 1e-12, 1.0));
  EXPECT_FALSE(within(kNan, 1e300));
  EXPECT_FALSE(within(kInf, 1e300));
}

TEST(CheckStatistics, SummarisesAField) {
  FieldStatistics f("/pick", "", "pixel_point", action::Unit::pixel);
  EXPECT_EQ(f.count(), 0);
  EXPECT_EQ(f.fraction_within(), 1.0);
  EXPECT_TRUE(std::isnan(f.max()));
  EXPECT_FALSE(f.worst());

  EXPECT_TRUE(f.add(0.0, 1e-6, {"a.png", 0}));
  EXPECT_TRUE(f.add(2.0, 1e-6, {"a.png", 1}));
  EXPECT_FALSE(f.add(2.0, 1e-6, {"a.png", 2}));  // a tie keeps the first worst case
  EXPECT_FALSE(f.add(0.0, 1e-6, {"b.png", 3}));
  EXPECT_EQ(f.count(), 4);
  EXPECT_EQ(f.beyond(), 2);
  EXPECT_DOUBLE_EQ(f.max(), 2.0);
  EXPECT_DOUBLE_EQ(f.mean(), 1.0);
  EXPECT_DOUBLE_EQ(f.p95(), 2.0);
  EXPECT_DOUBLE_EQ(f.fraction_within(), 0.5);
  ASSERT_TRUE(f.worst());
  EXPECT_EQ(f.worst()->image, "a.png");
  EXPECT_EQ(f.worst()->element, 1);
  EXPECT_EQ(f.path(), "/pick");
  EXPECT_EQ(f.unit(), action::Unit::pixel);
}

TEST(CheckStatistics, KeepsTheRangeOfTolerances) {
  FieldStatistics f("/pick", "", "pixel_point", action::Unit::pixel);
  f.add(0.5, 1e-6, {"exact.png", 1});
  f.add(0.5, 1.0, {"turned.png", 1});
  EXPECT_EQ(f.min_tolerance(), 1e-6);
  EXPECT_EQ(f.max_tolerance(), 1.0);
  EXPECT_EQ(f.beyond(), 1);
}

TEST(CheckStatistics, ANanDistanceIsTheWorstAndBeyondTolerance) {
  FieldStatistics f("/angle", "", "planar_angle", action::Unit::radian);
  f.add(5.0, 10.0, {"a.png", 1});
  EXPECT_TRUE(f.add(kNan, 10.0, {"a.png", 2}));
  f.set_worst_detail({{"expected", 1}});
  EXPECT_EQ(f.beyond(), 1);
  EXPECT_EQ(f.max(), kInf);
  EXPECT_EQ(f.worst()->element, 2);
  EXPECT_EQ(f.worst_detail()["expected"], 1);
}

}  // namespace
}  // namespace eq::check
