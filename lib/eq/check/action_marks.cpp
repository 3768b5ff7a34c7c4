#include "eq/check/action_marks.hpp"

#include <numbers>
#include <optional>

#include "eq/error.hpp"

namespace eq::check {
namespace {

// The field's value at `pointer` after its slice, as numbers; nothing when it is not numbers.
std::optional<std::vector<double>> numbers_at(const action::Schema::Field& field,
                                              const action::Pointer& pointer,
                                              const action::Json& action) {
  const action::Json* value = nullptr;
  try {
    value = &pointer.get(action);
  } catch (const Error&) {
    return std::nullopt;
  }
  std::vector<double> out;
  auto take = [&](const action::Json& v) {
    if (!v.is_number())
      return false;
    out.push_back(v.get<double>());
    return true;
  };
  if (value->is_number())
    return take(*value) ? std::optional(out) : std::nullopt;
  if (!value->is_array())
    return std::nullopt;
  const std::size_t begin = field.slice ? field.slice->begin : 0;
  const std::size_t end = field.slice ? field.slice->end : value->size();
  for (std::size_t i = begin; i < end && i < value->size(); ++i) {
    if (!take((*value)[i]))
      return std::nullopt;
  }
  return out;
}

}  // namespace

std::vector<SheetMark> action_marks(const action::Schema& schema, const action::Json& action,
                                    const cv::Scalar& colour, bool hollow, cv::Point2d centre) {
  std::vector<SheetMark> points, arrows;
  for (const action::Schema::Field& field : schema.fields()) {
    if (field.type != "pixel_point" && field.type != "planar_angle")
      continue;
    action::Json attributes = action::Json::object();
    field.behaviour->describe(attributes);
    std::vector<action::Pointer> pointers;
    try {
      pointers = field.pointer.expand(action);
    } catch (const Error&) {
      continue;
    }
    for (const action::Pointer& pointer : pointers) {
      const auto numbers = numbers_at(field, pointer, action);
      if (field.type == "pixel_point" && numbers && numbers->size() == 2) {
        const bool yx = attributes.value("order", "xy") == "yx";
        const double x = yx ? (*numbers)[1] : (*numbers)[0];
        const double y = yx ? (*numbers)[0] : (*numbers)[1];
        points.push_back({SheetMark::Kind::point, {x, y}, 0.0, colour, hollow});
      } else if (field.type == "planar_angle" && numbers && numbers->size() == 1) {
        double angle = (*numbers)[0];
        if (attributes.value("units", "rad") == "deg")
          angle *= std::numbers::pi / 180.0;
        if (attributes.value("sense", "ccw") == "cw")
          angle = -angle;
        arrows.push_back({SheetMark::Kind::arrow, centre, angle, colour, hollow});
      }
    }
  }
  for (SheetMark& arrow : arrows) {
    if (!points.empty())
      arrow.at = points.front().at;
    points.push_back(arrow);
  }
  return points;
}

}  // namespace eq::check
