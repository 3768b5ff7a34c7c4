#include "eq/action/frame_map.hpp"

#include <cmath>
#include <numbers>

#include "eq/error.hpp"

namespace eq::action {

Eigen::Matrix3d WorldMap::linear3() const {
  Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
  m.topLeftCorner<2, 2>() = planar.linear();
  return m;
}

bool WorldMap::orthogonal() const {
  const Eigen::Matrix2d l = planar.linear();
  return (l.transpose() * l - Eigen::Matrix2d::Identity()).cwiseAbs().maxCoeff() < 1e-9;
}

double WorldMap::angle() const {
  const Eigen::Matrix2d l = planar.linear();
  const double t = std::atan2(l(1, 0), l(0, 0));
  return t <= -std::numbers::pi ? std::numbers::pi : t;
}

double WorldMap::quaternion_angle() const {
  const double t = angle();
  return reverse_half_turn && std::abs(std::abs(t) - std::numbers::pi) < 1e-9 ? -std::numbers::pi
                                                                              : t;
}

void WorldMap::require_rotation(const std::string& where) const {
  if (!orthogonal()) {
    throw Error(where +
                ": the world map is not a rotation (the calibration scales or shears x and y "
                "differently), so it cannot turn an orientation");
  }
  if (mirrors()) {
    throw Error(where +
                ": the transform mirrors the world (a D<N> mirror element), and a 3-D "
                "orientation of a handed gripper has no mirror image; use a C<N> group");
  }
}

const WorldMap& FrameMap::require_world(const std::string& where, const std::string& type) const {
  if (!world) {
    throw Error(where + ": a " + type +
                " needs the pixel-to-world calibration of the frames (a schema \"calibration\" "
                "or a --preset)");
  }
  return *world;
}

std::optional<double> FrameMap::height_at(const Eigen::Vector2d& world_xy) const {
  if (!world || !heightmap || heightmap->empty()) {
    return std::nullopt;
  }
  const Eigen::Vector2d p = world->destination_calibration.inverse().apply(world_xy);
  const long col = std::lround(p.x());
  const long row = std::lround(p.y());
  if (col < 0 || row < 0 || col >= heightmap->cols || row >= heightmap->rows) {
    return std::nullopt;
  }
  cv::Mat one;
  (*heightmap)(cv::Rect(static_cast<int>(col), static_cast<int>(row), 1, 1)).convertTo(one, CV_64F);
  return world->z_min + one.at<double>(0, 0);
}

}  // namespace eq::action
