#include "eq/check/verdict.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "eq/error.hpp"

namespace eq::check {
namespace {

using action::Unit;

TEST(CheckVerdict, PixelToleranceDependsOnExactness) {
  const Tolerances defaults;
  EXPECT_EQ(tolerance_for(Unit::pixel, defaults, true), 1e-6);
  EXPECT_EQ(tolerance_for(Unit::pixel, defaults, false), 1.0);
  Tolerances given;
  given.pixels = 0.25;
  EXPECT_EQ(tolerance_for(Unit::pixel, given, true), 0.25);
  EXPECT_EQ(tolerance_for(Unit::pixel, given, false), 0.25);
}

TEST(CheckVerdict, AngleToleranceIsInRadiansAndConvertedForDegrees) {
  Tolerances t;
  EXPECT_EQ(tolerance_for(Unit::radian, t, true), 1e-6);
  EXPECT_EQ(tolerance_for(Unit::radian, t, false), 1e-6);
  t.angle_radians = std::numbers::pi / 180.0;
  EXPECT_DOUBLE_EQ(tolerance_for(Unit::degree, t, true), 1.0);
  EXPECT_EQ(tolerance_for(Unit::radian, t, true), std::numbers::pi / 180.0);
}

TEST(CheckVerdict, InvariantFieldsMustBeEqualUnlessToldOtherwise) {
  Tolerances t;
  t.pixels = 5.0;
  t.angle_radians = 5.0;
  t.world = 5.0;
  t.map = 5.0;
  EXPECT_EQ(tolerance_for(Unit::none, t, true), 0.0);
  EXPECT_EQ(tolerance_for(Unit::none, t, false), 0.0);
  t.invariant = 0.5;
  EXPECT_EQ(tolerance_for(Unit::none, t, false), 0.5);
}

// A Ravens heightmap pixel is 3.125 mm: one pixel of slack on an interpolated orbit is that
// much on the table, not a metre (the pixel tolerance's number read as world units).
TEST(CheckVerdict, WorldToleranceIsThePixelToleranceOnTheTable) {
  Tolerances t;
  t.world_per_pixel = 0.003125;
  EXPECT_DOUBLE_EQ(tolerance_for(Unit::world, t, false), 0.003125);
  EXPECT_EQ(tolerance_for(Unit::world, t, true), 1e-6);  // 3.1e-9 m is below float noise
  t.pixels = 2.0;
  EXPECT_DOUBLE_EQ(tolerance_for(Unit::world, t, false), 0.00625);
  t.world = 0.02;
  EXPECT_EQ(tolerance_for(Unit::world, t, false), 0.02);
  EXPECT_EQ(tolerance_for(Unit::world, t, true), 0.02);
  Tolerances pusht;
  pusht.world_per_pixel = 512.0 / 96.0;
  EXPECT_DOUBLE_EQ(tolerance_for(Unit::world, pusht, false), 512.0 / 96.0);
}

// The perspective presets' calibrations give directions, not lengths (one world unit per
// pixel): an interpolated orbit needs a world tolerance from the user, an exact one does not.
TEST(CheckVerdict, AnApproximateCalibrationHasNoDefaultWorldToleranceWhenInterpolated) {
  Tolerances t;
  t.world_approximation = "a perspective camera";
  EXPECT_EQ(tolerance_for(Unit::world, t, true), 1e-6);
  try {
    tolerance_for(Unit::world, t, false);
    FAIL() << "no error";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("give --world-tolerance"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("(a perspective camera)"), std::string::npos) << e.what();
  }
  t.world = 0.01;
  EXPECT_EQ(tolerance_for(Unit::world, t, false), 0.01);
  EXPECT_EQ(tolerance_for(Unit::pixel, t, false), 1.0);  // other units are not concerned
}

TEST(CheckVerdict, MapToleranceIsAFractionOfTheRangeByExactness) {
  Tolerances t;
  EXPECT_EQ(tolerance_for(Unit::map, t, true), 1e-6);
  EXPECT_EQ(tolerance_for(Unit::map, t, false), 0.1);
  t.pixels = 3.0;  // not a pixel unit
  EXPECT_EQ(tolerance_for(Unit::map, t, false), 0.1);
  t.map = 0.25;
  EXPECT_EQ(tolerance_for(Unit::map, t, true), 0.25);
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
