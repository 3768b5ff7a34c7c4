#pragma once
// Affine maps of pixel coordinates.
//
// An Affine2 maps a pixel point p = [x, y] (x = column, y = row, integer values at pixel
// centres, y down; conventions section 1) to A p + b. It is stored as a 3x3 homogeneous matrix
// whose last row is (0, 0, 1). Composition follows function composition: (f * g)(p) = f(g(p)).
// Angles are radians, positive = counter-clockwise as displayed.

#include <Eigen/Dense>
#include <opencv2/core.hpp>

namespace eq {

class Affine2 {
 public:
  Affine2() : m_matrix(Eigen::Matrix3d::Identity()) {}
  explicit Affine2(const Eigen::Matrix3d& matrix);

  // The map from its two rows [[a, b, c], [d, e, f]]: x' = a x + b y + c, y' = d x + e y + f.
  static Affine2 from_rows(const Eigen::Matrix<double, 2, 3>& rows);
  static Affine2 translation(double dx, double dy);
  // p -> centre + linear (p - centre).
  static Affine2 about(const Eigen::Matrix2d& linear, const Eigen::Vector2d& centre);

  Affine2 operator*(const Affine2& inner) const { return Affine2(m_matrix * inner.m_matrix); }
  // Throws eq::Error when the map is singular.
  Affine2 inverse() const;

  Eigen::Vector2d apply(const Eigen::Vector2d& point) const;
  // The linear part only: how a displacement (a pixel vector) maps.
  Eigen::Vector2d apply_vector(const Eigen::Vector2d& vector) const;

  Eigen::Matrix2d linear() const { return m_matrix.topLeftCorner<2, 2>(); }
  Eigen::Vector2d offset() const { return m_matrix.topRightCorner<2, 1>(); }
  Eigen::Matrix<double, 2, 3> rows() const { return m_matrix.topRows<2>(); }
  const Eigen::Matrix3d& matrix() const { return m_matrix; }

  // True when the linear part reverses orientation (a mirror is involved).
  bool mirrors() const { return linear().determinant() < 0; }
  // The rotation angle of the linear part, CCW as displayed, in (-pi, pi]. For a map that
  // mirrors, the angle of linear * diag(-1, 1), i.e. of the rotation applied after the mirror.
  double rotation_angle() const;

  // The 2x3 matrix in OpenCV's layout (for cv::warpAffine, src -> dst).
  cv::Matx23d to_cv() const;

  // Largest absolute difference of matrix entries.
  double distance(const Affine2& other) const;

 private:
  Eigen::Matrix3d m_matrix;
};

}  // namespace eq
