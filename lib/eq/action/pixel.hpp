#pragma once
// The pixel field types, pixel_point and pixel_vector (conventions section 1).
//
// A value is two numbers: [x, y] (x = column, y = row, in pixels, integers at pixel centres,
// y down), or [row, col] with the attribute "order": "yx" (CLIPort's and Ravens' (u, v)); the
// mapped value keeps the order it came in. A point p maps to map(p). A vector v (a push, the
// offset between two points) maps by the linear part only, so translations do not move it.
// distance() is Euclidean, in pixels.

#include "eq/action/field_type.hpp"

namespace eq::action {

FieldTypeInfo pixel_point_type();
FieldTypeInfo pixel_vector_type();

}  // namespace eq::action
