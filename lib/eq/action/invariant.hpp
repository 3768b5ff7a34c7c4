#pragma once
// The invariant field type: a value the group does not change (a gripper command, CLIPort's
// relative place yaw, a language instruction; conventions section 5).
//
// Any JSON value; apply() returns it unchanged. Naming a field invariant documents it and lets
// eq-check compare it: distance() is 0 for equal values, |a - b| for two numbers and 1 for any
// other difference.

#include "eq/action/field_type.hpp"

namespace eq::action {

FieldTypeInfo invariant_type();

}  // namespace eq::action
