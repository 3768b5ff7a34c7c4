#include "eq/action/presets.hpp"

#include "eq/diagnostics.hpp"
#include "eq/error.hpp"

namespace eq::action {
namespace {

// Ravens / CLIPort (ravens:utils/utils.py pix_to_xyz; cliport:agents/transporter.py act()).
// Heightmap 160 columns x 320 rows, column <-> +x, row <-> +y, x = x_min + col s.
const char* const kCliport = R"({
  "name": "cliport",
  "description": "Ravens/CLIPort pick and place on 320 x 160 top-down heightmaps",
  "calibration": {"bounds": [[0.25, 0.75], [-0.5, 0.5], [0.0, 0.28]], "pixel_size": 0.003125},
  "fields": [
    {"path": "/pose0/0", "type": "world_point", "z": "heightmap"},
    {"path": "/pose0/1", "type": "quaternion", "order": "xyzw", "motion": "invariant"},
    {"path": "/pose1/0", "type": "world_point", "z": "heightmap"},
    {"path": "/pose1/1", "type": "quaternion", "order": "xyzw", "motion": "invariant"},
    {"path": "/pick", "type": "pixel_point", "order": "yx", "slice": [0, 2], "optional": true},
    {"path": "/pick", "type": "invariant", "slice": [2, 3], "optional": true},
    {"path": "/place", "type": "pixel_point", "order": "yx", "slice": [0, 2], "optional": true},
    {"path": "/place", "type": "invariant", "slice": [2, 3], "optional": true}
  ]
})";

// LIBERO's actions in the environment's units (robosuite OSC_POSE inputs: a base-frame position
// delta, an axis-angle delta, the gripper): what OpenVLA-OFT's server sends (oft:vla-scripts/
// deploy.py answers predict_action's output, which modeling_prismatic.py _unnormalize_actions has
// already mapped back from q01/q99), what openpi's LIBERO policy answers (its output transforms
// un-normalise), and what LIBERO's demonstrations store. No normalisation step: a turn acts on
// the values as they are.
const char* const kLibero = R"preset({
  "name": "libero",
  "description": "LIBERO chunks in the environment's units (OSC_POSE deltas): what OpenVLA-OFT's and openpi's servers send",
  "calibration": {
    "pixel_to_world": [[1, 0, 0], [0, -1, 0]],
    "approximate": "LIBERO's agent view is a perspective camera, so a turn of its image is only roughly a turn of the world about +z"
  },
  "fields": [
    {"path": "/actions/*", "type": "world_vector", "slice": [0, 3]},
    {"path": "/actions/*", "type": "axis_angle", "motion": "base_delta", "slice": [3, 6]},
    {"path": "/actions/*", "type": "invariant", "slice": [6, 7]}
  ]
})preset";

// The same actions normalised, as OpenVLA-OFT's action head outputs them before
// _unnormalize_actions (oft:prismatic/vla/constants.py, materialize.py masks,
// modeling_prismatic.py): un-normalised with q01/q99 before the turn, re-normalised after.
const char* const kOpenvlaLibero = R"preset({
  "name": "openvla-libero",
  "description": "OpenVLA-OFT on LIBERO: 8 x 7 normalised chunks of OSC_POSE deltas (the model's raw output, before un-normalisation)",
  "calibration": {
    "pixel_to_world": [[1, 0, 0], [0, -1, 0]],
    "approximate": "LIBERO's agent view is a perspective camera, so a turn of its image is only roughly a turn of the world about +z"
  },
  "normalization": [
    {"path": "/actions/*", "mask": [true, true, true, true, true, true, false], "epsilon": 1e-8}
  ],
  "fields": [
    {"path": "/actions/*", "type": "world_vector", "slice": [0, 3]},
    {"path": "/actions/*", "type": "axis_angle", "motion": "base_delta", "slice": [3, 6]},
    {"path": "/actions/*", "type": "invariant", "slice": [6, 7]}
  ]
})preset";

// RT-1 / OXE fractal20220817_data (TFDS catalogue): base-relative deltas.
const char* const kRt1 = R"({
  "name": "rt1",
  "description": "RT-1 (fractal20220817_data): base-frame position and roll-pitch-yaw deltas",
  "calibration": {
    "pixel_to_world": [[1, 0, 0], [0, -1, 0]],
    "approximate": "RT-1's camera is a perspective view, so a turn of its image is only roughly a turn of the world about +z"
  },
  "fields": [
    {"path": "/world_vector", "type": "world_vector"},
    {"path": "/rotation_delta", "type": "euler", "axes": "xyz", "motion": "base_delta"},
    {"path": "/gripper_closedness_action", "type": "invariant"},
    {"path": "/terminate_episode", "type": "invariant", "optional": true}
  ]
})";

// Diffusion Policy Push-T (diffusion_policy:env/pusht/pusht_env.py): env x = column, y = row,
// the 96 x 96 image is the 512 x 512 canvas scaled; pixel centre c is env (c + 1/2) 512/96.
const char* const kPusht = R"({
  "name": "pusht",
  "description": "Diffusion Policy Push-T: chunks of 2-D absolute pusher targets in env units",
  "calibration": {
    "pixel_to_world": [[5.333333333333333, 0, 2.6666666666666665], [0, 5.333333333333333, 2.6666666666666665]]
  },
  "fields": [
    {"path": "/action/*", "type": "world_point", "dims": 2}
  ]
})";

// RLBench EndEffectorPoseViaPlanning/IK, absolute world frame (rlbench:action_modes).
const char* const kRlbench = R"({
  "name": "rlbench",
  "description": "RLBench end-effector poses [x, y, z, qx, qy, qz, qw], absolute world frame",
  "fields": [
    {"path": "/action", "type": "pose", "rotation": "quaternion", "order": "xyzw", "slice": [0, 7]}
  ]
})";

}  // namespace

const std::vector<PresetInfo>& presets() {
  static const std::vector<PresetInfo> table = {
      {"cliport", "Ravens/CLIPort pick and place (pose0/pose1, Ravens heightmap calibration)",
       kCliport, ""},
      {"libero",
       "LIBERO chunks in the environment's units: what OpenVLA-OFT's and openpi's servers send "
       "(approximate)",
       kLibero, ""},
      {"openvla-libero",
       "OpenVLA-OFT on LIBERO: 8 x 7 normalised chunks, the model's output before "
       "un-normalisation (approximate)",
       kOpenvlaLibero, ""},
      {"rt1", "RT-1: world_vector, rotation_delta (roll-pitch-yaw), gripper (approximate)", kRt1,
       ""},
      {"pusht", "Diffusion Policy Push-T: 2-D absolute targets in env units", kPusht, ""},
      {"rlbench", "RLBench absolute end-effector poses with xyzw quaternions", kRlbench,
       "the rlbench preset needs the pixel-to-world calibration of your observation: give it "
       "with -s '{\"calibration\": {...}, \"fields\": []}' (see eq-uncanon(1), PRESETS)"},
  };
  return table;
}

std::vector<std::string> preset_names() {
  std::vector<std::string> names;
  for (const auto& p : presets()) {
    names.push_back(p.name);
  }
  return names;
}

const PresetInfo& find_preset(const std::string& name) {
  for (const auto& p : presets()) {
    if (p.name == name) {
      return p;
    }
  }
  std::string list;
  for (const auto& known : preset_names()) {
    list += (list.empty() ? "" : ", ") + known;
  }
  throw UsageError("unknown preset " + quote(name) + did_you_mean(name, preset_names()) +
                   "; the presets are " + list);
}

}  // namespace eq::action
