#pragma once
// Field shorthands: a schema field on one command-line word (eq-uncanon -f).
//
//   POINTER=TYPE[,key=value...]      e.g. /angle=planar_angle,units=deg,wrap=[-180,180]
//
// The pointer ends at the first '=' (a pointer with '=' in it needs a schema file). Items are
// separated by commas outside brackets, so an array value keeps its commas. A value that reads
// as JSON (a number, an array, true, a quoted string) is that JSON value; any other value is a
// string: "units=deg" and "units=\"deg\"" are the same.

#include <string>

#include "eq/action/json.hpp"

namespace eq::action {

// The field description {"path": POINTER, "type": TYPE, key: value, ...}. Throws eq::Error
// naming the shorthand when it has no '=', no type, an item without '=' or a key twice.
Json parse_shorthand(const std::string& shorthand);

}  // namespace eq::action
