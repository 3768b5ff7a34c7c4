#pragma once
// The world field types: world_point, world_vector and yaw (conventions section 5).
//
// They need the frames' pixel-to-world calibration (calibration.hpp); the world map W and its
// linear part L come from FrameMap::world.
//   world_point   [x, y, z] (or [x, y] with "dims": 2), in the calibration's unit: (x, y) maps
//                 by W, z is kept, or with "z": "heightmap" re-read from the heightmap of the
//                 destination frame at the mapped pixel (rounded, as Ravens' xyz_to_pix), as
//                 z_min + height; kept when no heightmap is given or the pixel is outside it.
//   world_vector  [dx, dy, dz] (or 2 numbers): (dx, dy) maps by L, dz kept. A base-frame delta
//                 position, a world displacement.
//   yaw           a world planar angle, positive from +x towards +y (counter-clockwise seen
//                 from above with z up); "units" "rad" (default) or "deg"; "wrap" [lo, hi] as
//                 planar_angle's. A rotation by phi adds phi (a half turn adds or subtracts half a
//                 turn so that mapping twice is exact); a mirror L = R(phi) diag(1, -1) gives
//                 phi - yaw.
// Mirrors are allowed for all three: points and directions have mirror images. distance():
// Euclidean in the world's unit; yaw: |a - b| modulo a full turn.

#include "eq/action/field_type.hpp"

namespace eq::action {

FieldTypeInfo world_point_type();
FieldTypeInfo world_vector_type();
FieldTypeInfo yaw_type();

}  // namespace eq::action
