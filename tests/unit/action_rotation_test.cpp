// The 3-D rotation representations against independent oracles: axis rotations written out
// by hand with std::cos and std::sin, Eigen's AngleAxis and Quaternion, closed forms for
// quarter turns.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>

#include "eq/action/rotation.hpp"
#include "eq/error.hpp"

namespace eq::action {
namespace {

// R about x, y or z by t, typed in from the textbook (right-handed, CCW looking down the axis).
Eigen::Matrix3d hand_rotation(int axis, double t) {
  const double c = std::cos(t);
  const double s = std::sin(t);
  Eigen::Matrix3d r;
  if (axis == 0) {
    r << 1, 0, 0, 0, c, -s, 0, s, c;
  } else if (axis == 1) {
    r << c, 0, s, 0, 1, 0, -s, 0, c;
  } else {
    r << c, -s, 0, s, c, 0, 0, 0, 1;
  }
  return r;
}

std::vector<std::string> all_orders() {
  std::vector<std::string> out;
  const std::string letters = "xyz";
  for (char a : letters) {
    for (char b : letters) {
      for (char c : letters) {
        if (a != b && b != c) {
          const std::string lower{a, b, c};
          out.push_back(lower);
          std::string upper = lower;
          for (auto& ch : upper) {
            ch = static_cast<char>(ch - 'a' + 'A');
          }
          out.push_back(upper);
        }
      }
    }
  }
  return out;
}

TEST(ActionRotation, TwentyFourEulerNames) {
  EXPECT_EQ(all_orders().size(), 24u);
  for (const auto& name : all_orders()) {
    EXPECT_EQ(EulerAxes::parse(name, "w").name(), name);
  }
  for (const char* bad : {"xxy", "xYz", "xy", "abc", "xyzx", "zzz"}) {
    EXPECT_THROW(EulerAxes::parse(bad, "the field /r"), Error) << bad;
  }
}

TEST(ActionRotation, EulerMatchesHandComposedProducts) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  for (const auto& name : all_orders()) {
    const EulerAxes axes = EulerAxes::parse(name, "w");
    for (int trial = 0; trial < 20; ++trial) {
      const Eigen::Vector3d e(angle(rng), angle(rng), angle(rng));
      // Extrinsic "abc": fixed axes, the first angle acts first, so it stands rightmost.
      Eigen::Matrix3d oracle;
      const int i = axes.axes[0], j = axes.axes[1], k = axes.axes[2];
      if (axes.intrinsic) {
        oracle = hand_rotation(i, e[0]) * hand_rotation(j, e[1]) * hand_rotation(k, e[2]);
      } else {
        oracle = hand_rotation(k, e[2]) * hand_rotation(j, e[1]) * hand_rotation(i, e[0]);
      }
      EXPECT_LT((euler_to_matrix(e, axes) - oracle).cwiseAbs().maxCoeff(), 1e-14) << name;
    }
  }
}

TEST(ActionRotation, EulerFromMatrixIsInCanonicalRangeAndExact) {
  for (const auto& name : all_orders()) {
    const EulerAxes axes = EulerAxes::parse(name, "w");
    for (int trial = 0; trial < 50; ++trial) {
      const Eigen::Matrix3d r = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
      const Eigen::Vector3d e = matrix_to_euler(r, axes);
      EXPECT_LT((euler_to_matrix(e, axes) - r).cwiseAbs().maxCoeff(), 1e-12) << name;
      EXPECT_GT(e[0], -std::numbers::pi);
      EXPECT_LE(e[0], std::numbers::pi);
      EXPECT_GT(e[2], -std::numbers::pi);
      EXPECT_LE(e[2], std::numbers::pi);
      if (axes.proper()) {
        EXPECT_GE(e[1], 0.0) << name;
        EXPECT_LE(e[1], std::numbers::pi) << name;
      } else {
        EXPECT_LE(std::abs(e[1]), std::numbers::pi / 2) << name;
      }
      // Angles in the canonical ranges come back as they went in.
      const Eigen::Vector3d again = matrix_to_euler(euler_to_matrix(e, axes), axes);
      EXPECT_LT((again - e).cwiseAbs().maxCoeff(), 1e-9) << name;
    }
  }
}

TEST(ActionRotation, GimbalLockKeepsTheRotation) {
  for (const auto& name : all_orders()) {
    const EulerAxes axes = EulerAxes::parse(name, "w");
    const double middle = axes.proper() ? 0.0 : std::numbers::pi / 2;
    const Eigen::Matrix3d r = euler_to_matrix(Eigen::Vector3d(0.3, middle, -0.5), axes);
    const Eigen::Vector3d e = matrix_to_euler(r, axes);
    EXPECT_LT((euler_to_matrix(e, axes) - r).cwiseAbs().maxCoeff(), 1e-9) << name;
  }
}

TEST(ActionRotation, AxisAngleAgainstEigenAngleAxis) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::Vector3d w = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    w *= (trial % 7) * 0.9;  // angles from 0 to 5.4 rad, beyond pi and below 2 pi
    const Eigen::Quaterniond q = axis_angle_to_quaternion(w);
    const Eigen::Matrix3d oracle =
        w.norm() == 0 ? Eigen::Matrix3d::Identity()
                      : Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
    EXPECT_LT((q.toRotationMatrix() - oracle).cwiseAbs().maxCoeff(), 1e-14);
    // Angles below 2 pi come back as they went in (robosuite's 2 acos(w) range).
    EXPECT_LT((quaternion_to_axis_angle(q) - w).cwiseAbs().maxCoeff(), 1e-12) << w.transpose();
  }
  EXPECT_LT(quaternion_to_axis_angle(Eigen::Quaterniond::Identity()).norm(), 1e-300);
  EXPECT_LT((quaternion_to_axis_angle(axis_angle_to_quaternion(Eigen::Vector3d(1e-10, 0, 0))) -
             Eigen::Vector3d(1e-10, 0, 0))
                .norm(),
            1e-24);
}

TEST(ActionRotation, QuaternionProductIsMatrixProduct) {
  // A world quarter turn: qz = (0, 0, sin 45, cos 45), Rz = [[0, -1, 0], [1, 0, 0], [0, 0, 1]].
  const Eigen::Quaterniond qz(std::sqrt(0.5), 0, 0, std::sqrt(0.5));
  Eigen::Matrix3d rz;
  rz << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Quaterniond q = Eigen::Quaterniond::UnitRandom();
    EXPECT_LT(((qz * q).toRotationMatrix() - rz * q.toRotationMatrix()).cwiseAbs().maxCoeff(),
              1e-14);
    EXPECT_LT(
        ((qz * q * qz.conjugate()).toRotationMatrix() - rz * q.toRotationMatrix() * rz.transpose())
            .cwiseAbs()
            .maxCoeff(),
        1e-14);
  }
}

TEST(ActionRotation, GeodesicDistance) {
  const Eigen::Quaterniond a = Eigen::Quaterniond::UnitRandom();
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  EXPECT_NEAR(rotation_distance(a, a * turn), 0.7, 1e-12);
  EXPECT_NEAR(rotation_distance(a, Eigen::Quaterniond(-a.coeffs())), 0.0, 1e-7);  // q and -q
  EXPECT_NEAR(rotation_distance(a.toRotationMatrix(), (turn * a).toRotationMatrix()), 0.7, 1e-12);
}

TEST(ActionRotation, RotationMatrixCheck) {
  EXPECT_NO_THROW(check_rotation_matrix(Eigen::Matrix3d::Identity(), "/r"));
  EXPECT_THROW(check_rotation_matrix(Eigen::Matrix3d::Identity() * 2, "/r"), Error);
  EXPECT_THROW(check_rotation_matrix(Eigen::Matrix3d(Eigen::Vector3d(1, 1, -1).asDiagonal()), "/r"),
               Error);
}

}  // namespace
}  // namespace eq::action
