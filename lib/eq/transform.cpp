#include "eq/transform.hpp"

#include <cmath>
#include <numbers>

#include "eq/error.hpp"

namespace eq {

Affine2::Affine2(const Eigen::Matrix3d& matrix) : m_matrix(matrix) {
  m_matrix.row(2) << 0.0, 0.0, 1.0;
}

Affine2 Affine2::from_rows(const Eigen::Matrix<double, 2, 3>& rows) {
  Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
  m.topRows<2>() = rows;
  return Affine2(m);
}

Affine2 Affine2::translation(double dx, double dy) {
  Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
  m(0, 2) = dx;
  m(1, 2) = dy;
  return Affine2(m);
}

Affine2 Affine2::about(const Eigen::Matrix2d& linear, const Eigen::Vector2d& centre) {
  Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
  m.topLeftCorner<2, 2>() = linear;
  m.topRightCorner<2, 1>() = centre - linear * centre;
  return Affine2(m);
}

Affine2 Affine2::inverse() const {
  const Eigen::Matrix2d a = linear();
  const double det = a.determinant();
  if (!std::isfinite(det) || std::abs(det) < 1e-12) {
    throw Error("the transform is singular (determinant " + std::to_string(det) + ")");
  }
  const Eigen::Matrix2d inv = a.inverse();
  Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
  m.topLeftCorner<2, 2>() = inv;
  m.topRightCorner<2, 1>() = -inv * offset();
  return Affine2(m);
}

Eigen::Vector2d Affine2::apply(const Eigen::Vector2d& point) const {
  return linear() * point + offset();
}

Eigen::Vector2d Affine2::apply_vector(const Eigen::Vector2d& vector) const {
  return linear() * vector;
}

double Affine2::rotation_angle() const {
  Eigen::Matrix2d a = linear();
  if (mirrors())
    a = a * Eigen::DiagonalMatrix<double, 2>(-1.0, 1.0);
  // With y down, a CCW turn by t is [[cos t, sin t], [-sin t, cos t]].
  const double t = std::atan2(-a(1, 0), a(0, 0));
  // atan2(-0.0, -1) is -pi: a half turn whose matrix holds a +0.0 below the diagonal (an
  // inverse, a product) is +pi, as the range (-pi, pi] says.
  return t <= -std::numbers::pi ? std::numbers::pi : t;
}

cv::Matx23d Affine2::to_cv() const {
  return cv::Matx23d(m_matrix(0, 0), m_matrix(0, 1), m_matrix(0, 2), m_matrix(1, 0), m_matrix(1, 1),
                     m_matrix(1, 2));
}

double Affine2::distance(const Affine2& other) const {
  return (m_matrix - other.m_matrix).cwiseAbs().maxCoeff();
}

}  // namespace eq
