#pragma once
// The 3-D orientation field types, quaternion, axis_angle, euler and rotation_matrix, and the
// pose type (position + orientation) (conventions section 5; representations in rotation.hpp).
//
// The world turn is Rz, the 3-D lift of the world map's linear part (frame_map.hpp), applied
// according to the field's "motion":
//   absolute    (default) an orientation in the world frame: R' = Rz R (q' = qz q).
//   base_delta  a rotation applied in the world/base frame, R+ = D R (robosuite OSC, RT-1,
//               RLBench delta/world): D' = Rz D Rz^T; for an axis-angle delta, w' = Rz w.
//   tool_delta  a rotation in the tool frame, R+ = R D: unchanged.
//   invariant   a relative orientation the global turn does not change (CLIPort's place
//               yaw, relative to the pick): unchanged.
// A transform that mirrors the world is refused for every motion (a handed gripper has no
// mirror image; even a relative rotation changes its sense under a mirror), as is a world map
// that is not a rotation. distance() is the geodesic angle between the two rotations, in rad
// (deg for Euler angles in degrees).
//
// Attributes: quaternion "order" "xyzw" (default) or "wxyz"; euler "axes" (rotation.hpp, default
// "xyz") and "units" "rad" (default) or "deg"; rotation_matrix takes a 3x3 nested array or 9
// numbers row by row and writes the layout it read. Mapped Euler angles are in the canonical
// ranges of rotation.hpp; mapped quaternions keep the input's sign continuity (a product, never
// a conversion from a matrix) and its norm.
//
// pose: [x, y, z, o...] flat (e.g. RLBench [x, y, z, qx, qy, qz, qw]) or a pair
// [[x, y, z], o] (e.g. pybullet's (pos, quat)), o in the representation named by "rotation"
// (quaternion by default, with that representation's attributes). The position moves with the
// motion: absolute as a world_point (with "z": "heightmap" as world_point's), base_delta as a
// world_vector, tool_delta and invariant not at all.

#include "eq/action/field_type.hpp"

namespace eq::action {

FieldTypeInfo quaternion_type();
FieldTypeInfo axis_angle_type();
FieldTypeInfo euler_type();
FieldTypeInfo rotation_matrix_type();
FieldTypeInfo pose_type();

}  // namespace eq::action
