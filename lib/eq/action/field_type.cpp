#include "eq/action/field_type.hpp"

#include <cmath>

#include "eq/action/invariant.hpp"
#include "eq/action/map_field.hpp"
#include "eq/action/orientation.hpp"
#include "eq/action/pixel.hpp"
#include "eq/action/planar_angle.hpp"
#include "eq/action/world.hpp"
#include "eq/diagnostics.hpp"
#include "eq/error.hpp"

namespace eq::action {

const std::vector<FieldTypeInfo>& field_types() {
  static const std::vector<FieldTypeInfo> types = {
      pixel_point_type(),     pixel_vector_type(), planar_angle_type(),
      world_point_type(),     world_vector_type(), yaw_type(),
      quaternion_type(),      axis_angle_type(),   euler_type(),
      rotation_matrix_type(), pose_type(),         map_type(),
      invariant_type(),
  };
  return types;
}

std::vector<Measure> FieldType::measure(const Json& a, const Json& b, const std::string& where,
                                        const Comparison&) const {
  return {{"", unit(), distance(a, b, where)}};
}

std::vector<std::string> field_type_names() {
  std::vector<std::string> names;
  for (const auto& type : field_types()) {
    names.push_back(type.name);
  }
  return names;
}

const FieldTypeInfo& find_field_type(const std::string& name, const std::string& where) {
  for (const auto& type : field_types()) {
    if (type.name == name) {
      return type;
    }
  }
  std::string list;
  for (const auto& known : field_type_names()) {
    list += (list.empty() ? "" : ", ") + known;
  }
  throw Error(where + ": unknown field type " + quote(name) +
              did_you_mean(name, field_type_names()) + "; the types are " + list);
}

std::vector<double> read_numbers(const Json& value, std::size_t count, const std::string& where,
                                 const std::string& shape) {
  std::vector<double> numbers;
  if (count == 1 && value.is_number()) {
    numbers.push_back(value.get<double>());
  } else if (count > 1 && value.is_array() && value.size() == count) {
    for (const auto& v : value) {
      if (!v.is_number()) {
        break;
      }
      numbers.push_back(v.get<double>());
    }
  }
  bool finite = numbers.size() == count;
  for (double v : numbers) {
    finite = finite && std::isfinite(v);
  }
  if (!finite) {
    std::string hint;
    if (value.is_array() && value.size() > count) {
      hint = " (a \"slice\" picks " + std::to_string(count) + " components of a longer array)";
    }
    throw Error(where + " must be " + shape + ", not " + show(value) + hint);
  }
  return numbers;
}

Json float_json(double value) {
  return Json(value + 0.0);
}

}  // namespace eq::action
