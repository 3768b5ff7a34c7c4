#pragma once
// Action presets: schemas of published policies, as data (eq-uncanon --preset NAME).
//
// Each preset is one schema document (schema.hpp: fields, calibration, normalisation) written
// from the systems' own conventions (the facts are in the project's action-conventions notes;
// the man page eq-uncanon(1), PRESETS, has a table per preset). No preset is a code path: the
// field types do all the work, and a preset could as well be given with -s.
//   cliport         Ravens/CLIPort pick and place: pose0/pose1 positions through the Ravens
//                   heightmap calibration (bounds, 3.125 mm pixels, (row, col) order), z re-read
//                   from --heightmap; both xyzw quaternions invariant (the place yaw is relative to
//                   the pick); pick/place [row, col, theta] pixels when present.
//   libero          LIBERO chunks in the environment's units: base-frame delta position,
//                   axis-angle delta, gripper invariant, no normalisation; what OpenVLA-OFT's
//                   server and openpi's LIBERO policy send (both un-normalise before answering);
//                   approximate (LIBERO's agent view is a perspective camera).
//   openvla-libero  the same chunk normalised (q01/q99 from --bounds), as OpenVLA-OFT's action
//                   head outputs it before _unnormalize_actions; approximate.
//   rt1             RT-1 (fractal20220817_data): world_vector, rotation_delta as base-frame
//                   roll-pitch-yaw deltas, gripper; approximate (perspective camera).
//   pusht           Diffusion Policy Push-T: a chunk of 2-D absolute targets in env units
//                   (512 / 96 per image pixel).
//   rlbench         RLBench end-effector poses [x, y, z, qx, qy, qz, qw], absolute world frame;
//                   needs the observation's calibration from -s (the notes give none).

#include <string>
#include <vector>

#include "eq/action/json.hpp"

namespace eq::action {

struct PresetInfo {
  std::string name;
  std::string summary;  // one line
  std::string schema;   // the schema document (JSON text)
  std::string needs;    // empty, or what the user must add (a sentence for the message)
};

const std::vector<PresetInfo>& presets();
std::vector<std::string> preset_names();
// The preset named `name`; throws eq::UsageError listing the presets (with a did-you-mean).
const PresetInfo& find_preset(const std::string& name);

}  // namespace eq::action
