#pragma once
// What an action is mapped through.
//
// `pixels` maps pixel points of the frame an action is in (the source) to the frame it is wanted
// in (the destination): a transform record's from_canonical (eq-uncanon), its to_canonical
// (eq-uncanon --inverse) or an orbit element's to_element (eq-check). An Affine2 converts to a
// FrameMap implicitly; such a map carries no world part.
//
// `world` is present when the schema (or preset) gives a pixel-to-world calibration
// (calibration.hpp). It is the pixel map conjugated by the two frames' calibrations,
//   W = C_destination * pixels * C_source^-1     (homogeneous 2-D, world x and y),
// so its sense (image CCW = world CW in the Ravens layout) comes out of the numbers. Its 3-D
// lift acts on world vectors as [[L, 0], [0, 1]] with L = W's linear part: z is kept.
//
// `destination_size` (maps are resampled onto it), `heightmap` and `map_folder` are context for
// the map and world_point types; all are optional.

#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "eq/transform.hpp"

namespace eq::action {

struct WorldMap {
  Affine2 planar;                   // world (x, y) of the source frame -> of the destination
  Affine2 destination_calibration;  // destination pixel -> world (x, y)
  double z_min = 0.0;               // world z of height 0 in a heightmap
  std::string approximation;        // empty for an exact map; else why it is approximate
  // A half turn is its own inverse as a matrix but not as a quaternion (qz(pi)^2 = -1): the
  // quaternion of a half turn is qz(+pi) one way (eq-uncanon) and qz(-pi) the other way
  // (--inverse), so that mapping there and back returns a quaternion with its sign.
  bool reverse_half_turn = false;

  // L as a 3x3 matrix acting on world vectors, z kept.
  Eigen::Matrix3d linear3() const;
  bool mirrors() const { return planar.linear().determinant() < 0; }
  // True when L is orthogonal to 1e-9 (a rotation or a mirror, no scaling or shear).
  bool orthogonal() const;
  // The angle of L e_x from +x towards +y, in (-pi, pi]: the world turn (of the rotation that
  // follows the mirror, for a mirroring L).
  double angle() const;
  // angle(), except -pi for a half turn with reverse_half_turn: the angle of qz.
  double quaternion_angle() const;
  // Throws eq::Error "WHERE: ..." unless L is a proper rotation: 3-D orientations of a handed
  // gripper have no mirror image, and a scaled or sheared L is no rotation at all.
  void require_rotation(const std::string& where) const;
};

struct FrameMap {
  FrameMap(const Affine2& pixel_map) : pixels(pixel_map) {}  // implicit on purpose

  Affine2 pixels;
  std::optional<WorldMap> world;
  std::optional<cv::Size> source_size;       // W x H of the frame the action is in
  std::optional<cv::Size> destination_size;  // W x H of the destination frame
  const cv::Mat* heightmap = nullptr;        // of the destination frame, 1 channel
  std::string map_folder;                    // where turned map files go; empty = beside them
  // False in the audits, which never write files: a map field given as a file path is then read
  // and turned, and its value becomes the turned map inline (nested arrays), which is what the
  // audits compare; no file is written.
  bool map_files = true;
  std::string map_root;  // the folder of relative map file paths; empty: the current folder

  // The world part; throws eq::Error "WHERE: a TYPE needs the pixel-to-world calibration ..."
  // when there is none.
  const WorldMap& require_world(const std::string& where, const std::string& type) const;
  // z_min + the heightmap's value at the destination pixel of world (x, y), rounded to the
  // nearest pixel (Ravens' xyz_to_pix); none without a heightmap, a world part, or off the map.
  std::optional<double> height_at(const Eigen::Vector2d& world_xy) const;
};

}  // namespace eq::action
