#include "eq/check/verdict.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "eq/error.hpp"

namespace eq::check {

double tolerance_for(action::Unit unit, const Tolerances& tolerances, bool exact) {
  const double pixels =
      tolerances.pixels.value_or(exact ? kExactPixelTolerance : kInexactPixelTolerance);
  switch (unit) {
    case action::Unit::pixel:
      return pixels;
    case action::Unit::radian:
      return tolerances.angle_radians;
    case action::Unit::degree:
      return tolerances.angle_radians * 180.0 / std::numbers::pi;
    case action::Unit::world:
      if (tolerances.world)
        return *tolerances.world;
      if (!exact && !tolerances.world_approximation.empty()) {
        throw UsageError(
            "the calibration is approximate (" + tolerances.world_approximation +
            "), so its pixel size is no length: give --world-tolerance for the world fields of "
            "an interpolated orbit");
      }
      return std::max(kMinimumWorldTolerance, pixels * tolerances.world_per_pixel);
    case action::Unit::map:
      return tolerances.map.value_or(exact ? kExactMapTolerance : kInexactMapTolerance);
    case action::Unit::none:
      break;
  }
  return tolerances.invariant;
}

void check_tolerance(double value, const std::string& option) {
  if (!std::isfinite(value) || value < 0) {
    std::ostringstream text;
    text << value;
    throw UsageError(option + " must be a number >= 0, not " + quote(text.str()));
  }
}

ExitStatus verdict_status(long violations) {
  return violations == 0 ? kExitSuccess : kExitViolation;
}

}  // namespace eq::check
