#pragma once
// What an action is mapped through.
//
// `pixels` maps pixel points of the frame an action is in to the frame it is wanted in: a
// transform record's from_canonical (eq-uncanon), its to_canonical (eq-uncanon --inverse) or an
// orbit element's to_element (eq-check). Field types take a FrameMap rather than a bare Affine2
// so that types needing more than the pixel map (the world-frame types need each frame's
// pixel-to-world placement) can find it here without changing any signature. An Affine2
// converts to a FrameMap implicitly.

#include "eq/transform.hpp"

namespace eq::action {

struct FrameMap {
  FrameMap(const Affine2& pixel_map) : pixels(pixel_map) {}  // implicit on purpose

  Affine2 pixels;
};

}  // namespace eq::action
