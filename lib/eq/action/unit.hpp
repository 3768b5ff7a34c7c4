#pragma once
// The unit of an action field's distance (FieldType::measure), which decides the tolerance an
// audit judges it against (check/verdict.hpp) and how the report names it.
//
//   pixel   Euclidean distance in pixels of the frame the action is in (pixel points, vectors)
//   radian  angle between two orientations or planar angles, in [0, pi]
//   degree  the same for fields written in degrees
//   world   Euclidean distance in the calibration's world unit (metres for Ravens, env units
//           for Push-T): world points, vectors, and a pose's position
//   none    invariant fields: 0 when equal, |a - b| for two numbers, else 1
//   map     heat and affordance maps: the largest difference of two maps as a fraction of the
//           expected map's value range, allowing each value to come from a pixel's
//           neighbourhood on interpolated orbits (map_field.hpp)

#include <string>

namespace eq::action {

enum class Unit { pixel, radian, degree, world, none, map };

// The symbol in reports and JSON: "px", "rad", "deg", "world", "" (none), "map".
std::string unit_symbol(Unit unit);

}  // namespace eq::action
