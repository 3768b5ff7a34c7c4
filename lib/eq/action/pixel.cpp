#include "eq/action/pixel.hpp"

#include <cmath>

namespace eq::action {
namespace {

class PixelType : public FieldType {
 public:
  PixelType(bool point, bool yx) : m_point(point), m_yx(yx) {}

  int components() const override { return 2; }
  Unit unit() const override { return Unit::pixel; }

  Json apply(const Json& value, const FrameMap& map, const std::string& where) const override {
    const Eigen::Vector2d p = read(value, where);
    const Eigen::Vector2d q = m_point ? map.pixels.apply(p) : map.pixels.apply_vector(p);
    return m_yx ? Json::array({float_json(q.y()), float_json(q.x())})
                : Json::array({float_json(q.x()), float_json(q.y())});
  }

  double distance(const Json& a, const Json& b, const std::string& where) const override {
    return (read(a, where) - read(b, where)).norm();
  }

  void describe(Json& field) const override { field["order"] = m_yx ? "yx" : "xy"; }

 private:
  // The value as (x, y).
  Eigen::Vector2d read(const Json& value, const std::string& where) const {
    const auto v = read_numbers(value, 2, where, m_yx ? "[row, col] numbers" : "[x, y] numbers");
    return m_yx ? Eigen::Vector2d(v[1], v[0]) : Eigen::Vector2d(v[0], v[1]);
  }

  bool m_point;
  bool m_yx;
};

template <bool kPoint>
std::shared_ptr<const FieldType> parse_pixel(Attributes& attributes) {
  const bool yx = attributes.choice("order", {"xy", "yx"}, "xy") == "yx";
  return std::make_shared<PixelType>(kPoint, yx);
}

}  // namespace

FieldTypeInfo pixel_point_type() {
  return {"pixel_point",
          "a pixel [x, y] (or [row, col] with order=yx), mapped as a point",
          {"order"},
          parse_pixel<true>};
}

FieldTypeInfo pixel_vector_type() {
  return {"pixel_vector",
          "a pixel displacement [dx, dy] (or [drow, dcol] with order=yx), turned without the "
          "shift",
          {"order"},
          parse_pixel<false>};
}

}  // namespace eq::action
