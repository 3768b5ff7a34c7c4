#pragma once
// 3-D rotations in the representations policies emit, and conversions between them.
//
// Conventions (all right-handed, world +z up, angles in radians):
//   quaternion  Hamilton product; stored [x, y, z, w] ("xyzw", pybullet, scipy, RLBench) or
//               [w, x, y, z] ("wxyz", MuJoCo, transforms3d). Not normalised by this code: a
//               rotation by a unit quaternion keeps the norm of the one it acts on.
//   axis_angle  w = angle * axis, |w| the angle. from a quaternion: angle = 2 atan2(|v|, w) in
//               [0, 2 pi], as robosuite's quat2axisangle, so that a quaternion's sign carries
//               through (q and -q give angles a and 2 pi - a about opposite axes).
//   Euler       three letters naming the axes in the order the angles are given, as scipy
//               spells them: lowercase = extrinsic (fixed axes: "xyz" turns about x by a, then
//               about the fixed y by b, then the fixed z by c, R = Rz(c) Ry(b) Rx(a)),
//               uppercase = intrinsic (moving axes: "XYZ" is R = Rx(a) Ry(b) Rz(c)). Neighbouring
//               letters differ: 6 Tait-Bryan orders (xyz xzy yxz yzx zxy zyx) and 6 proper
//               Euler orders (xyx xzx yxy yzy zxz zyz), each extrinsic or intrinsic: 24 names.
//               Angles from a matrix are in canonical ranges: first and third in (-pi, pi],
//               middle in [-pi/2, pi/2] (Tait-Bryan) or [0, pi] (proper); at gimbal lock
//               (middle angle at the end of its range) the third angle is 0.

#include <Eigen/Geometry>
#include <array>
#include <string>

namespace eq::action {

struct EulerAxes {
  std::array<int, 3> axes{0, 1, 2};  // 0 = x, 1 = y, 2 = z, in the order the angles are given
  bool intrinsic = false;

  // Parses "xyz", "ZYX", ...; throws eq::Error "WHERE: ..." listing the valid names.
  static EulerAxes parse(const std::string& name, const std::string& where);
  std::string name() const;
  bool proper() const { return axes[0] == axes[2]; }
};

// The rotation about one axis (0, 1, 2) by `angle`.
Eigen::Matrix3d axis_rotation(int axis, double angle);
// The rotation the three angles give in `axes`.
Eigen::Matrix3d euler_to_matrix(const Eigen::Vector3d& angles, const EulerAxes& axes);
// Angles in canonical ranges (see above) with euler_to_matrix(angles) == r.
Eigen::Vector3d matrix_to_euler(const Eigen::Matrix3d& r, const EulerAxes& axes);

// exp and log between an axis-angle vector and a unit quaternion (see above for the range).
Eigen::Quaterniond axis_angle_to_quaternion(const Eigen::Vector3d& w);
Eigen::Vector3d quaternion_to_axis_angle(const Eigen::Quaterniond& q);

// The geodesic angle between two rotations, in [0, pi].
double rotation_distance(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);
double rotation_distance(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

// Throws eq::Error "WHERE must be a rotation matrix ..." unless r is orthonormal with det +1 to
// 1e-6.
void check_rotation_matrix(const Eigen::Matrix3d& r, const std::string& where);

}  // namespace eq::action
