#pragma once
// The map field type: a heatmap or affordance map turned exactly like the observation
// (conventions section 5).
//
// A map is in the pixel grid of the frame the action is in (the canonical canvas for
// eq-uncanon, the observation for --inverse) and is resampled onto the destination frame's
// grid through the same pixel map as points, with orbit.hpp's warp_image: an exact grid
// permutation for quarter turns and mirrors, otherwise "interpolation" "bilinear" (default) or
// "nearest", with "fill" (default 0) where the map does not reach. Its size must be the source
// frame's. A value is either
//   a path (a JSON string) to an image file of any format eq-tools reads: the turned map is
//   written atomically, in the same format, to the map folder (eq-uncanon --map-dir) under
//   the same file name, or without a map folder beside the input as NAME.mapped.EXT; the
//   value becomes the new path; or
//   nested arrays of numbers: rows of columns ("layout" "hw"), rows of columns of channels
//   ("hwc", CLIPort's (320, 160, 36) place maps) or channels of rows ("chw"); by default hw
//   for depth 2 and hwc for depth 3. Grid permutations copy the numbers exactly; other
//   elements resample each channel in 32-bit float.
// Channels are never reordered: the 36 rotation channels of a CLIPort place map hold yaws
// relative to the pick, which a global turn does not change, so they are not rolled. (A map
// whose channels are absolute orientations would need a roll; that is not offered.)
// distance(): the largest absolute difference of two nested maps of one shape; for paths,
// 0 when equal, else 1 (the files are not read). measure() is the audits' distance (unit.hpp):
// relative to the expected map's range, with a pixel of slack on interpolated orbits, over
// the pixels a Comparison's coverage marks; a map given as a path is read for it (relative
// paths against Comparison::map_root). With FrameMap::map_files false (the audits), apply()
// reads and turns a map file into an inline map (relative paths against FrameMap::map_root)
// and writes nothing, so the audits compare map files as they compare inline maps.

#include <opencv2/core.hpp>

#include "eq/action/field_type.hpp"
#include "eq/transform.hpp"

namespace eq::action {

FieldTypeInfo map_type();

// Where a map warped through `source_to_destination` from a `source`-sized frame onto a
// `destination`-sized one shows the source, not the fill: CV_8U, 255 at every destination
// pixel whose source point lies in [0, W - 1] x [0, H - 1] (to 1e-9; so bilinear samples
// mix no fill), else 0.
cv::Mat map_coverage(const Affine2& source_to_destination, cv::Size source, cv::Size destination);

}  // namespace eq::action
