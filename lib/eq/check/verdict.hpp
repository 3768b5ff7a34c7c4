#pragma once
// Which tolerance a distance is judged against, and the audits' verdicts as exit statuses.
//
// Distances come from action::Schema::compare, each in its unit (action/unit.hpp), and each
// unit has its own tolerance (eq-check(1), TOLERANCES):
//   pixel   --pixel-tolerance: by default 1e-6 px when the orbit is exact (every element a grid
//           permutation) and 1.0 px when it is interpolated;
//   radian  --angle-tolerance, in radians (default 1e-6);
//   degree  the same, converted;
//   world   --world-tolerance, in the calibration's world unit: by default the pixel tolerance
//           times the calibration's pixel size (a pixel's width on the table), at least 1e-6;
//           with an approximate calibration (the perspective presets, whose pixel-to-world map
//           gives directions only) an interpolated orbit has no default: tolerance_for throws
//           eq::UsageError asking for --world-tolerance;
//   none    --invariant-tolerance (default 0: invariant fields must be equal);
//   map     --map-tolerance, a fraction of the expected map's value range: by default 1e-6 on
//           exact orbits and 0.1 on interpolated ones (where values may also move by a pixel).
// A verdict passes when every distance is within its tolerance.

#include <optional>
#include <string>

#include "eq/action/unit.hpp"
#include "eq/exit_status.hpp"

namespace eq::check {

inline constexpr double kExactPixelTolerance = 1e-6;
inline constexpr double kInexactPixelTolerance = 1.0;
inline constexpr double kDefaultAngleTolerance = 1e-6;
inline constexpr double kMinimumWorldTolerance = 1e-6;
inline constexpr double kExactMapTolerance = 1e-6;
inline constexpr double kInexactMapTolerance = 0.1;
// Canonical images of an inexact orbit may differ by this mean absolute grey level.
inline constexpr double kDefaultImageTolerance = 1.0;

struct Tolerances {
  std::optional<double> pixels;  // none: the default for the orbit (see above)
  double angle_radians = kDefaultAngleTolerance;
  std::optional<double> world;      // none: from the pixel tolerance (see above)
  double world_per_pixel = 1.0;     // the calibration's pixel size (Calibration::pixel_size)
  std::string world_approximation;  // why the calibration is approximate; empty when exact
  std::optional<double> map;        // none: the default for the orbit
  double invariant = 0.0;
};

// The tolerance for a distance in `unit` on an orbit that is `exact` or not.
double tolerance_for(action::Unit unit, const Tolerances& tolerances, bool exact);

// Throws eq::UsageError naming the option unless `value` is finite and >= 0.
void check_tolerance(double value, const std::string& option);

// kExitSuccess when `violations` is 0, else kExitViolation.
ExitStatus verdict_status(long violations);

}  // namespace eq::check
