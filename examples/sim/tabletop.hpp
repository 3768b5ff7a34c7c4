#pragma once
// The tabletop in MuJoCo: a table, kBlocks L blocks (free bodies), their pads (drawn on the
// table, no collision), a mocap suction gripper (invisible to the camera) and a fixed overhead
// camera; the pick-place primitive executed in physics; success.
//
// The camera looks straight down at the table centre from kCameraZ with image right = +x and
// image up = +y, and sees a kViewSide square of the table at z = 0. It is a pinhole (MuJoCo
// 2.2.2 has no orthographic camera); pixels map to world points at a stated height through
// that pinhole (pixel_to_world, world_to_pixel), exactly. Turning the world about the optical
// axis turns the image about its centre ((W-1)/2, (H-1)/2), so quarter turns of a layout give
// quarter turns of its picture.
//
// An action is CLIPort's pick-place primitive in image pixels:
//   {"pick": [x, y], "place": [x, y], "yaw": radians}
// pick and place are pixels ([column, row], eq(7)) read at the height of a block's top; yaw is
// the turn of the gripper (and what it holds) about the pick point, counter-clockwise as
// displayed: relative, so a turn of the whole scene leaves it unchanged (eq-uncanon: invariant).
// Executed as: approach above the pick, descend to the surface under it, grip when that surface
// is a block's top within kGripReach, lift, carry while turning, lower until the block's bottom
// is just above the table, release, lift away, settle.

#include <array>
#include <string>

#include <mujoco/mujoco.h>

#include "renderer.hpp"
#include "scene.hpp"

namespace sim {

inline constexpr double kCameraZ = 6.0;                      // metres above the table
inline constexpr double kViewSide = 0.4;                     // metres of table across the image
inline constexpr double kPickHeight = 2 * kBlockHalfHeight;  // where pixels are read: a top
inline constexpr double kHeightUnit = 0.0005;  // metres per unit of the height channel
inline constexpr double kSuccessDistance = 0.015;
inline constexpr double kSuccessYaw = 15.0 * kPi / 180.0;
inline constexpr double kGripReach = 0.004;  // suction holds a top within 4 mm below the cup

struct Action {
  double pick_x, pick_y;    // pixels
  double place_x, place_y;  // pixels
  double yaw;               // radians, CCW as displayed
};

// What one executed action did.
struct ActionResult {
  int gripped = -1;  // the block the suction held, or -1 (a missed pick)
  double sim_seconds = 0;
};

// Where each block is against its pad.
struct BlockState {
  double distance = 0;   // metres, block origin to pad origin, in the plane
  double yaw_error = 0;  // radians, wrapped
  double tilt = 0;       // radians between the block's z axis and the world's
  double z = 0;          // block origin's height
  bool placed = false;   // within kSuccessDistance and kSuccessYaw, upright, on the table
};

class Tabletop {
 public:
  // Builds the model for `size` x `size` pixel frames. Throws std::runtime_error.
  explicit Tabletop(int size);
  ~Tabletop();
  Tabletop(const Tabletop&) = delete;
  Tabletop& operator=(const Tabletop&) = delete;

  // Puts the scene's blocks and pads in place and lets the blocks settle.
  void reset(const Scene& scene);
  // Executes one pick-place action in physics.
  ActionResult execute(const Action& action);
  std::array<BlockState, kBlocks> blocks() const;
  bool success() const;

  // The observation: size x size x 4, RGB then the height above the table in kHeightUnit
  // (rounded, clamped to 255). Renders lazily: the first call builds the EGL context.
  std::vector<std::uint8_t> observe();

  // Pixel [x, y] <-> world (x, y) at height z, through the camera's pinhole.
  std::array<double, 2> pixel_to_world(double px, double py, double z) const;
  std::array<double, 2> world_to_pixel(double x, double y, double z) const;

  // The scripted expert's next action (block 0 first, then 1; blocks already placed are
  // skipped), from the simulator's true poses; false when every block is placed.
  bool expert_action(Action& action) const;

  int size() const { return m_size; }
  const mjModel* model() const { return m_model; }

 private:
  // Moves the mocap gripper from where it is to (x, y, z) with yaw `yaw` over `seconds`,
  // stepping the physics, on a smooth (smoothstep) path.
  void move_gripper(double x, double y, double z, double yaw, double seconds);
  void step(int count);
  double surface_below(double x, double y, int& geom) const;
  Pose block_pose(int i) const;
  void settle(double max_seconds);

  int m_size;
  mjModel* m_model = nullptr;
  mjData* m_data = nullptr;
  Renderer* m_renderer = nullptr;
  int m_camera = -1;
  int m_gripper_mocap = -1;
  std::array<int, kBlocks> m_block_body{}, m_block_qpos{}, m_block_dof{}, m_pad_mocap{}, m_weld{};
  std::array<Pose, kBlocks> m_pads{};
  double m_gripper_yaw = 0;
  double m_focal = 0;  // pixels: (size / 2) / tan(fovy / 2)
};

}  // namespace sim
