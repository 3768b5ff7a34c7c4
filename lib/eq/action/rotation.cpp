#include "eq/action/rotation.hpp"

#include <cmath>
#include <numbers>

#include "eq/error.hpp"

namespace eq::action {
namespace {

// Into (-pi, pi].
double wrap_pi(double a) {
  double r = std::remainder(a, 2.0 * std::numbers::pi);
  return r <= -std::numbers::pi ? r + 2.0 * std::numbers::pi : r;
}

// Intrinsic angles (a, b, c) with r = R_i(a) R_j(b) R_k(c), i = axes[0] ... in canonical ranges.
// Eigen's eulerAngles solves the same product with a in [0, pi]; the other solution of the pair
// is (a + pi, pi - b, c + pi) for Tait-Bryan orders and (a + pi, -b, c + pi) for proper ones.
Eigen::Vector3d intrinsic_angles(const Eigen::Matrix3d& r, const std::array<int, 3>& axes) {
  Eigen::Vector3d e = r.eulerAngles(axes[0], axes[1], axes[2]);
  const bool proper = axes[0] == axes[2];
  const double b = proper ? e[1] : wrap_pi(e[1]);
  const bool in_range = proper ? (b >= 0.0) : (std::abs(b) <= std::numbers::pi / 2);
  if (!in_range) {
    e = Eigen::Vector3d(e[0] + std::numbers::pi, proper ? -b : std::numbers::pi - b,
                        e[2] + std::numbers::pi);
  }
  e[0] = wrap_pi(e[0]);
  e[1] = proper ? e[1] : wrap_pi(e[1]);
  e[2] = wrap_pi(e[2]);
  // Gimbal lock: only a + c (or a - c) is defined; put it all in the first angle.
  const double middle_cos = proper ? std::sin(e[1]) : std::cos(e[1]);
  if (std::abs(middle_cos) < 1e-12 && e[2] != 0.0) {
    const Eigen::Matrix3d first = r * (axis_rotation(axes[1], e[1])).transpose();
    const int i = axes[0];
    const int j = (i + 1) % 3;
    const int k = (i + 2) % 3;
    e[0] = wrap_pi(std::atan2(first(k, j), first(j, j)));
    e[2] = 0.0;
  }
  return e;
}

}  // namespace

EulerAxes EulerAxes::parse(const std::string& name, const std::string& where) {
  EulerAxes out;
  bool good = name.size() == 3;
  bool lower = false;
  bool upper = false;
  for (std::size_t i = 0; good && i < 3; ++i) {
    const char c = name[i];
    lower = lower || (c >= 'x' && c <= 'z');
    upper = upper || (c >= 'X' && c <= 'Z');
    if (c >= 'x' && c <= 'z') {
      out.axes[i] = c - 'x';
    } else if (c >= 'X' && c <= 'Z') {
      out.axes[i] = c - 'X';
    } else {
      good = false;
    }
  }
  good = good && !(lower && upper) && out.axes[0] != out.axes[1] && out.axes[1] != out.axes[2];
  if (!good) {
    throw Error(where +
                ": the Euler axes must be three of x, y, z with no letter twice in a row, "
                "lowercase = extrinsic (\"xyz\"), uppercase = intrinsic (\"XYZ\"), not \"" +
                name + "\"");
  }
  out.intrinsic = upper;
  return out;
}

std::string EulerAxes::name() const {
  std::string out;
  for (int a : axes) {
    out += static_cast<char>((intrinsic ? 'X' : 'x') + a);
  }
  return out;
}

Eigen::Matrix3d axis_rotation(int axis, double angle) {
  return Eigen::AngleAxisd(angle, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
}

Eigen::Matrix3d euler_to_matrix(const Eigen::Vector3d& angles, const EulerAxes& axes) {
  const Eigen::Matrix3d r0 = axis_rotation(axes.axes[0], angles[0]);
  const Eigen::Matrix3d r1 = axis_rotation(axes.axes[1], angles[1]);
  const Eigen::Matrix3d r2 = axis_rotation(axes.axes[2], angles[2]);
  // Intrinsic: the moving axes compose to the right; extrinsic: fixed axes to the left.
  return axes.intrinsic ? Eigen::Matrix3d(r0 * r1 * r2) : Eigen::Matrix3d(r2 * r1 * r0);
}

Eigen::Vector3d matrix_to_euler(const Eigen::Matrix3d& r, const EulerAxes& axes) {
  if (axes.intrinsic) {
    return intrinsic_angles(r, axes.axes);
  }
  // Extrinsic (a, b, c) about i, j, k is intrinsic (c, b, a) about k, j, i.
  const Eigen::Vector3d e = intrinsic_angles(r, {axes.axes[2], axes.axes[1], axes.axes[0]});
  return {e[2], e[1], e[0]};
}

Eigen::Quaterniond axis_angle_to_quaternion(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  // sin(angle / 2) / angle, by its series near 0.
  const double k = angle < 1e-8 ? 0.5 - angle * angle / 48.0 : std::sin(angle / 2) / angle;
  return Eigen::Quaterniond(std::cos(angle / 2), k * w.x(), k * w.y(), k * w.z());
}

Eigen::Vector3d quaternion_to_axis_angle(const Eigen::Quaterniond& q) {
  const Eigen::Quaterniond u = q.normalized();
  const double s = u.vec().norm();
  const double angle = 2.0 * std::atan2(s, u.w());
  // angle / s, by its series near s = 0 (then w = +-1).
  const double k = s < 1e-8 ? 2.0 / u.w() : angle / s;
  return k * u.vec();
}

double rotation_distance(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const Eigen::Quaterniond d = a.normalized().conjugate() * b.normalized();
  return 2.0 * std::atan2(d.vec().norm(), std::abs(d.w()));
}

double rotation_distance(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return rotation_distance(Eigen::Quaterniond(a), Eigen::Quaterniond(b));
}

void check_rotation_matrix(const Eigen::Matrix3d& r, const std::string& where) {
  const double off = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(off < 1e-6) || !(r.determinant() > 0)) {
    throw Error(where + " must be a rotation matrix (orthonormal, determinant +1, to 1e-6)");
  }
}

}  // namespace eq::action
