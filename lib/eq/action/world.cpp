#include "eq/action/world.hpp"

#include <cmath>
#include <numbers>
#include <optional>

#include "eq/action/planar_angle.hpp"
#include "eq/error.hpp"

namespace eq::action {
namespace {

constexpr double kPi = std::numbers::pi;

std::size_t read_dims(Attributes& attributes) {
  const double dims = attributes.number("dims").value_or(3);
  if (dims != 2 && dims != 3) {
    attributes.bad("dims", "2 or 3");
  }
  return static_cast<std::size_t>(dims);
}

std::string shape(std::size_t dims, bool point) {
  return dims == 3 ? (point ? "[x, y, z] numbers" : "[dx, dy, dz] numbers")
                   : (point ? "[x, y] numbers" : "[dx, dy] numbers");
}

Json numbers_json(const std::vector<double>& v) {
  Json out = Json::array();
  for (double x : v) {
    out.push_back(float_json(x));
  }
  return out;
}

class WorldVectorType : public FieldType {
 public:
  WorldVectorType(bool point, std::size_t dims, bool z_from_heightmap)
      : m_point(point), m_dims(dims), m_z_from_heightmap(z_from_heightmap) {}

  int components() const override { return static_cast<int>(m_dims); }
  bool needs_world() const override { return true; }
  Unit unit() const override { return Unit::world; }

  Json apply(const Json& value, const FrameMap& map, const std::string& where) const override {
    std::vector<double> v = read_numbers(value, m_dims, where, shape(m_dims, m_point));
    const WorldMap& world = map.require_world(where, m_point ? "world_point" : "world_vector");
    const Eigen::Vector2d xy(v[0], v[1]);
    const Eigen::Vector2d mapped = m_point ? world.planar.apply(xy) : world.planar.apply_vector(xy);
    v[0] = mapped.x();
    v[1] = mapped.y();
    if (m_point && m_dims == 3 && m_z_from_heightmap) {
      if (const auto z = map.height_at(mapped)) {
        v[2] = *z;
      }
    }
    return numbers_json(v);
  }

  double distance(const Json& a, const Json& b, const std::string& where) const override {
    const auto va = read_numbers(a, m_dims, where, shape(m_dims, m_point));
    const auto vb = read_numbers(b, m_dims, where, shape(m_dims, m_point));
    double sum = 0.0;
    for (std::size_t i = 0; i < m_dims; ++i) {
      sum += (va[i] - vb[i]) * (va[i] - vb[i]);
    }
    return std::sqrt(sum);
  }

  void describe(Json& field) const override {
    field["dims"] = m_dims;
    if (m_point) {
      field["z"] = m_z_from_heightmap ? "heightmap" : "keep";
    }
  }

 private:
  bool m_point;
  std::size_t m_dims;
  bool m_z_from_heightmap;
};

std::shared_ptr<const FieldType> parse_point(Attributes& attributes) {
  const std::size_t dims = read_dims(attributes);
  const bool heightmap = attributes.choice("z", {"keep", "heightmap"}, "keep") == "heightmap";
  if (heightmap && dims != 3) {
    attributes.bad("z", "\"keep\" for a point of 2 dims");
  }
  return std::make_shared<WorldVectorType>(true, dims, heightmap);
}

std::shared_ptr<const FieldType> parse_vector(Attributes& attributes) {
  return std::make_shared<WorldVectorType>(false, read_dims(attributes), false);
}

class YawType : public FieldType {
 public:
  YawType(bool degrees, std::optional<std::pair<double, double>> wrap)
      : m_degrees(degrees), m_wrap(wrap) {}

  int components() const override { return 1; }
  bool needs_world() const override { return true; }
  Unit unit() const override { return m_degrees ? Unit::degree : Unit::radian; }

  Json apply(const Json& value, const FrameMap& map, const std::string& where) const override {
    const double h = m_degrees ? 180.0 : kPi;
    const double t = read_numbers(value, 1, where, "a number")[0];
    const WorldMap& world = map.require_world(where, "yaw");
    if (!world.orthogonal()) {
      throw Error(where +
                  ": the world map is not a rotation (the calibration scales or shears "
                  "x and y differently), so it cannot turn a yaw");
    }
    const double phi = world.angle() / kPi * h;
    double mapped;
    if (world.mirrors()) {
      mapped = phi - t;
    } else if (std::abs(std::abs(phi) - h) < 1e-9 * h) {
      mapped = std::fmod(std::floor(t / h), 2.0) == 0.0 ? t - h : t + h;
    } else {
      mapped = t + phi;
    }
    return float_json(wrapped(mapped));
  }

  double distance(const Json& a, const Json& b, const std::string& where) const override {
    const double turn = m_degrees ? 360.0 : 2.0 * kPi;
    return std::abs(std::remainder(
        read_numbers(a, 1, where, "a number")[0] - read_numbers(b, 1, where, "a number")[0], turn));
  }

  void describe(Json& field) const override {
    field["units"] = m_degrees ? "deg" : "rad";
    if (m_wrap) {
      field["wrap"] = Json::array({m_wrap->first, m_wrap->second});
    }
  }

 private:
  double wrapped(double v) const { return wrap_angle(v, m_wrap); }

  bool m_degrees;
  std::optional<std::pair<double, double>> m_wrap;
};

std::shared_ptr<const FieldType> parse_yaw(Attributes& attributes) {
  const bool degrees = attributes.choice("units", {"rad", "deg"}, "rad") == "deg";
  const auto wrap = attributes.interval("wrap");
  const double turn = degrees ? 360.0 : 2.0 * kPi;
  if (wrap && std::abs((wrap->second - wrap->first) - turn) > 1e-9 * turn) {
    attributes.bad("wrap", degrees ? "[lo, lo + 360]" : "[lo, lo + 2 pi]");
  }
  return std::make_shared<YawType>(degrees, wrap);
}

}  // namespace

FieldTypeInfo world_point_type() {
  return {"world_point",
          "a world point [x, y, z]: (x, y) through the world map, z kept (dims=2|3, "
          "z=keep|heightmap)",
          {"dims", "z"},
          parse_point};
}

FieldTypeInfo world_vector_type() {
  return {"world_vector",
          "a world displacement [dx, dy, dz] (a base-frame delta position): (dx, dy) turned, dz "
          "kept (dims=2|3)",
          {"dims"},
          parse_vector};
}

FieldTypeInfo yaw_type() {
  return {"yaw",
          "a world planar angle, CCW from above (units=rad|deg, wrap=[lo,hi])",
          {"units", "wrap"},
          parse_yaw};
}

}  // namespace eq::action
