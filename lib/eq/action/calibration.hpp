#pragma once
// The pixel-to-world calibration of an observation and of the canonical canvas (conventions
// section 5), and the FrameMap of one action built from it and a transform record.
//
// A calibration maps a pixel [x, y] (x = column, y = row, integers at pixel centres) to world
// (X, Y), in the world's unit (metres for Ravens, env units for Push-T), by a 2-D affine map.
// Schema JSON (the "calibration" member of a schema):
//   {"pixel_to_world": [[a, b, c], [d, e, f]],       // X = a x + b y + c, Y = d x + e y + f
//    "canonical_pixel_to_world": [[...], [...]],     // optional: see below
//    "z_min": 0.0,                                   // optional: world z of height 0
//    "approximate": "why"}                           // optional: the map is not exact
// or, for a top-down heightmap in the Ravens layout (column <-> +x, row <-> +y):
//   {"bounds": [[x_min, x_max], [y_min, y_max], [z_min, z_max]], "pixel_size": s}
// which is pixel_to_world [[s, 0, x_min], [0, s, y_min]] and z_min = bounds[2][0] (Ravens'
// pix_to_xyz: x = x_min + col s, y = y_min + row s, with Ravens' integer index = our pixel
// coordinate).
//
// The canonical canvas: when "canonical_pixel_to_world" is absent, the canonical image is read
// as a picture of the same world placed as the observation was on the canvas, so a canvas
// pixel q shows the world point C_obs(q - offset): C_canon = C_obs * placement^-1, the offset
// being the record's canvas offset (a 160 x 320 Ravens map padded to 320 x 320 sits at
// (80, 0), and the canvas covers x in [0, 1]). The world map of an action is then the pixel map
// conjugated by the two calibrations (frame_map.hpp), a rotation about the world point at the
// canvas centre. The placement is the canvas policy's, without a translation canonicalizer's
// shift: canonical images are centred on their object, and one calibration reads them all, so
// that two identical canonical images (of I and of a turned or moved I) give a policy the same
// world; mapping back then takes the shift out with the record's from_canonical.

#include <optional>
#include <string>

#include "eq/action/frame_map.hpp"
#include "eq/action/json.hpp"
#include "eq/record.hpp"

namespace eq::action {

struct Calibration {
  Affine2 observation;               // observation pixel -> world (X, Y)
  std::optional<Affine2> canonical;  // canonical pixel -> world; derived when absent
  double z_min = 0.0;
  std::string approximation;  // empty when the map is exact

  // Parses the forms above; throws eq::Error naming `where` and the bad member.
  static Calibration from_json(const Json& json, const std::string& where);
  Json to_json() const;

  // The canonical canvas's calibration for actions of `record` (given or derived).
  Affine2 canonical_for(const TransformRecord& record) const;
  // The world length of one observation pixel: sqrt |det| of the observation map's linear part
  // (0.003125 m for Ravens).
  double pixel_size() const;
};

// The calibration of an image that is itself the canvas of `record` (a turned copy g . I that
// eq-check gives the policy): its pixels show the world the canvas shows, C_obs placement^-1,
// and its own canonical canvas keeps `calibration`'s canonical map when one is given.
Calibration canvas_calibration(const Calibration& calibration, const TransformRecord& record);

// The map of one action of `record`: canonical -> original (inverse false, eq-uncanon) or
// original -> canonical (inverse true), with its world part when `calibration` is given and the
// destination frame's size.
FrameMap frame_map_for(const TransformRecord& record, bool inverse, const Calibration* calibration);

}  // namespace eq::action
