#include "eq/check/verdict.hpp"

#include <cmath>
#include <numbers>
#include <sstream>

#include "eq/error.hpp"

namespace eq::check {

double tolerance_for(const std::string& unit, const Tolerances& tolerances, bool exact) {
  if (unit == "rad")
    return tolerances.angle_radians;
  if (unit == "deg")
    return tolerances.angle_radians * 180.0 / std::numbers::pi;
  if (unit.empty())
    return 0.0;
  if (tolerances.pixels)
    return *tolerances.pixels;
  return exact ? kExactPixelTolerance : kInexactPixelTolerance;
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
