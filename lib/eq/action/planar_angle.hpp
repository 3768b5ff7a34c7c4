#pragma once
// The planar_angle field type: an angle in the image plane (conventions section 1).
//
// Attributes: "units" "rad" (default) or "deg"; "sense" "ccw" (default: positive =
// counter-clockwise as displayed, y down) or "cw"; "period" the angle's symmetry (default a
// full turn; 180 degrees for a two-finger grasp), which must divide the full turn; "wrap"
// [lo, hi] to write mapped values in [lo, hi), a width that is a multiple of the period.
// Without "wrap" values are not wrapped.
//
// An angle follows the direction it points in, d = (cos t, -sin t) in pixel coordinates. With r
// the map's rotation_angle() in (-pi, pi] and h half a turn, all in the field's units and sense
// turned to ccw:
//   proper map:    t' = t + r. A half turn (r = +-pi) subtracts h from t in [2kh, (2k+1)h) and
//                  adds h to t in [(2k-1)h, 2kh), so that mapping twice returns t exactly.
//   mirroring map: t' = c - t with c = h + r taken in (-h, h] (the brief's (pi - t) + r,
//                  modulo a full turn); a mirror is its own inverse, so again exact.
// This holds for maps whose linear part is a rotation or a mirror, as every transform record's
// is. distance() is |a - b| modulo the period, in the field's units.

#include <optional>
#include <utility>

#include "eq/action/field_type.hpp"

namespace eq::action {

FieldTypeInfo planar_angle_type();

// `v` brought into [lo, hi) by whole multiples of hi - lo; `v` itself without a range. Shared
// by the angle types (planar_angle, yaw) that take a "wrap" attribute.
double wrap_angle(double v, const std::optional<std::pair<double, double>>& range);

}  // namespace eq::action
