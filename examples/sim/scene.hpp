#pragma once
// The tabletop task's scenes: where the blocks and their target pads lie, how scenes are sampled
// from a seed, turned about the table centre, and read and written as JSON.
//
// World frame: metres, z up, the table top at z = 0 and its centre at the origin. A planar pose
// is (x, y, yaw), yaw in radians counter-clockwise seen from above (from +x towards +y). The
// overhead camera looks straight down at the origin with image right = +x and image up = +y, so
// an angle counter-clockwise as displayed is counter-clockwise seen from above (eq(7)'s sense).
//
// A block is an L of two boxes (kArm: the long arm along the block's x axis, its centre the
// block's origin; kFoot: the short arm at the arm's -x end, towards +y), so that its yaw is
// visible and unambiguous: no turn maps the L onto itself, and no turn maps it onto its mirror
// image. A pad is the same L, a little larger, drawn on the table. Block i belongs on pad i.
//
// A scene is a layout (the untouched sample) and a turn: every pose of the layout turned by
// `turn` about the table centre. Sampling puts every yaw within kLayoutYaw of zero and every
// object inside the disk that stays in view under any turn, with no two objects overlapping.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace sim {

inline constexpr int kBlocks = 2;  // K: blocks and pads
inline constexpr double kPi = 3.14159265358979323846;

// Block geometry (half sizes, metres), in the block's own frame.
struct Box {
  double cx, cy;  // centre
  double hx, hy;  // half extents along the block's x and y
};
inline constexpr Box kArm{0.0, 0.0, 0.035, 0.0125};
inline constexpr Box kFoot{-0.0225, 0.0225, 0.0125, 0.01};
inline constexpr double kBlockHalfHeight = 0.015;  // blocks are 3 cm tall
inline constexpr double kPadScale = 1.15;          // pads are the L scaled by this
inline constexpr double kPadHeight = 0.001;        // pads stand 1 mm above the table

// Sampling: the layout's yaws lie in [-kLayoutYaw, kLayoutYaw]; every object's origin within
// kPlacementRadius of the centre (so the whole L stays inside the camera's inscribed disk
// under any turn); objects kept kGap apart.
inline constexpr double kLayoutYaw = 25.0 * kPi / 180.0;
inline constexpr double kPlacementRadius = 0.12;
inline constexpr double kGap = 0.012;

struct Pose {
  double x = 0, y = 0, yaw = 0;
};

struct Scene {
  std::string id;                    // a name for logs ("seen-0003")
  std::array<Pose, kBlocks> blocks;  // the layout, before the turn
  std::array<Pose, kBlocks> pads;
  double turn = 0;  // radians, about the table centre

  // The poses as placed in the world: the layout turned by `turn`.
  Pose block(int i) const;
  Pose pad(int i) const;
};

// The sets of the benchmark. Each scene n of a set comes from the same layout n (and the same
// seen turn, uniform in [-10, 10] degrees) for a given seed: seen keeps it; unseen-90 adds 90,
// 180 or 270 degrees; unseen-any adds a turn uniform in [30, 330] degrees; angle:D adds D
// degrees (for the sweep over test angles).
enum class SetKind { seen, unseen90, unseen_any, angle };
struct SetSpec {
  SetKind kind = SetKind::seen;
  double degrees = 0;  // for angle
};
// Parses "seen", "unseen-90", "unseen-any" or "angle:D"; throws std::invalid_argument.
SetSpec parse_set(const std::string& text);

// Scene n (0-based) of a set, sampled from `seed`.
Scene sample_scene(std::uint64_t seed, int n, const SetSpec& set, const std::string& prefix);

// JSON: {"id": ..., "turn": radians, "blocks": [[x, y, yaw], ...], "pads": [...]}. Reading
// checks every member (numbers finite, K poses each) and throws std::invalid_argument with a
// sentence saying what is wrong.
nlohmann::json to_json(const Scene& scene);
Scene scene_from_json(const nlohmann::json& j);

// The world corners of the two boxes of an L at `pose`, scaled by `scale`, grown by `margin`.
std::array<std::array<std::array<double, 2>, 4>, 2> footprint(const Pose& pose, double scale,
                                                              double margin);
// Whether two Ls overlap (separating-axis test on their boxes).
bool overlap(const Pose& a, double scale_a, const Pose& b, double scale_b, double margin);

// a wrapped into (-pi, pi].
double wrap_angle(double a);

}  // namespace sim
