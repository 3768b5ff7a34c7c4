#pragma once
// What of an action a contact sheet can draw (contact_sheet.hpp): its pixel points and its
// planar angles, read through the schema.
//
// Every value of a "pixel_point" field (wildcards expanded, slices applied, "order": "yx"
// honoured) becomes a point mark; every value of a "planar_angle" field (its "units" and
// "sense" honoured) an arrow whose tail is the action's first pixel point, or `centre` when it
// has none. Other field types (vectors, world coordinates, rotations, invariants) are not drawn.
// Values that do not have the field's shape are skipped: the audits report those.

#include <opencv2/core.hpp>
#include <vector>

#include "eq/action/schema.hpp"
#include "eq/check/contact_sheet.hpp"

namespace eq::check {

std::vector<SheetMark> action_marks(const action::Schema& schema, const action::Json& action,
                                    const cv::Scalar& colour, bool hollow, cv::Point2d centre);

}  // namespace eq::check
