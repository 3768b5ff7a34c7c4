#include "eq/check/verdict.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "eq/error.hpp"

namespace eq::check {
namespace {

TEST(CheckVerdict, PixelToleranceDependsOnExactness) {
  const Tolerances defaults;
  EXPECT_EQ(tolerance_for("px", defaults, true), 1e-6);
  EXPECT_EQ(tolerance_for("px", defaults, false), 1.0);
  Tolerances given;
  given.pixels = 0.25;
  EXPECT_EQ(tolerance_for("px", given, true), 0.25);
  EXPECT_EQ(tolerance_for("px", given, false), 0.25);
  EXPECT_EQ(tolerance_for("m", given, false), 0.25);  // other units: the pixel tolerance's value
}

TEST(CheckVerdict, AngleToleranceIsInRadiansAndConvertedForDegrees) {
  Tolerances t;
  EXPECT_EQ(tolerance_for("rad", t, true), 1e-6);
  EXPECT_EQ(tolerance_for("rad", t, false), 1e-6);
  t.angle_radians = std::numbers::pi / 180.0;
  EXPECT_DOUBLE_EQ(tolerance_for("deg", t, true), 1.0);
  EXPECT_EQ(tolerance_for("rad", t, true), std::numbers::pi / 180.0);
}

TEST(CheckVerdict, InvariantFieldsMustBeEqual) {
  Tolerances t;
  t.pixels = 5.0;
  t.angle_radians = 5.0;
  EXPECT_EQ(tolerance_for("", t, true), 0.0);
  EXPECT_EQ(tolerance_for("", t, false), 0.0);
}

TEST(CheckVerdict, RejectsNegativeAndNonFiniteTolerances) {
  EXPECT_NO_THROW(check_tolerance(0.0, "--tolerance"));
  EXPECT_NO_THROW(check_tolerance(3.5, "--tolerance"));
  EXPECT_THROW(check_tolerance(-1.0, "--tolerance"), UsageError);
  EXPECT_THROW(check_tolerance(std::numeric_limits<double>::quiet_NaN(), "--tolerance"),
               UsageError);
  EXPECT_THROW(check_tolerance(std::numeric_limits<double>::infinity(), "--angle-tolerance"),
               UsageError);
  try {
    check_tolerance(-2.5, "--angle-tolerance");
  } catch (const UsageError& e) {
    EXPECT_STREQ(e.what(), "--angle-tolerance must be a number >= 0, not '-2.5'");
  }
}

TEST(CheckVerdict, ExitStatusIsOneForAnyViolation) {
  EXPECT_EQ(verdict_status(0), kExitSuccess);
  EXPECT_EQ(verdict_status(1), kExitViolation);
  EXPECT_EQ(verdict_status(1000), kExitViolation);
}

}  // namespace
}  // namespace eq::check
