#pragma once
// Which tolerance a distance is judged against, and the audits' verdicts as exit statuses.
//
// Distances come from action::Schema::compare in the field's own unit:
//   px         pixel points and vectors: the pixel tolerance, by default 1e-6 px when the orbit
//              is exact (every element a grid permutation) and 1.0 px when it is interpolated;
//   rad, deg   planar angles: the angle tolerance (given in radians, default 1e-6, converted
//              for fields in degrees);
//   ""         invariant fields: they must be equal (tolerance 0);
//   any other  (units of future field types, e.g. metres) the pixel tolerance's value.
// A verdict passes when every distance is within its tolerance.

#include <optional>
#include <string>

#include "eq/exit_status.hpp"

namespace eq::check {

inline constexpr double kExactPixelTolerance = 1e-6;
inline constexpr double kInexactPixelTolerance = 1.0;
inline constexpr double kDefaultAngleTolerance = 1e-6;
// Canonical images of an inexact orbit may differ by this mean absolute grey level.
inline constexpr double kDefaultImageTolerance = 1.0;

struct Tolerances {
  std::optional<double> pixels;  // none: the default for the orbit (see above)
  double angle_radians = kDefaultAngleTolerance;
};

// The tolerance for a distance in `unit` on an orbit that is `exact` or not.
double tolerance_for(const std::string& unit, const Tolerances& tolerances, bool exact);

// Throws eq::UsageError naming the option unless `value` is finite and >= 0.
void check_tolerance(double value, const std::string& option);

// kExitSuccess when `violations` is 0, else kExitViolation.
ExitStatus verdict_status(long violations);

}  // namespace eq::check
