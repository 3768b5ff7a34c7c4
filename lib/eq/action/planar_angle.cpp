#include "eq/action/planar_angle.hpp"

#include <cmath>
#include <numbers>
#include <optional>

#include "eq/error.hpp"

namespace eq::action {
namespace {

constexpr double kSnap = 1e-9;  // relative tolerance for "a half turn", "divides the turn"

bool is_whole_multiple(double ratio) {
  return ratio >= 1.0 - kSnap && std::abs(ratio - std::round(ratio)) < kSnap * ratio;
}

std::string number_text(double v) {
  return show(Json(v));
}

class PlanarAngle : public FieldType {
 public:
  PlanarAngle(bool degrees, bool clockwise, double period,
              std::optional<std::pair<double, double>> wrap)
      : m_degrees(degrees), m_clockwise(clockwise), m_period(period), m_wrap(wrap) {}

  int components() const override { return 1; }
  Unit unit() const override { return m_degrees ? Unit::degree : Unit::radian; }

  Json apply(const Json& value, const FrameMap& map, const std::string& where) const override {
    const double h = half_turn();
    const double sense = m_clockwise ? -1.0 : 1.0;
    const double t = sense * read(value, where);
    const double angle = map.pixels.rotation_angle();
    double mapped;
    if (!map.pixels.mirrors()) {
      if (std::abs(std::abs(angle) - std::numbers::pi) < kSnap) {
        mapped = std::fmod(std::floor(t / h), 2.0) == 0.0 ? t - h : t + h;
      } else {
        mapped = t + angle / std::numbers::pi * h;
      }
    } else {
      double c = std::remainder(h + angle / std::numbers::pi * h, 2.0 * h);
      if (std::abs(std::abs(c) - h) < kSnap * h) {
        c = h;
      }
      mapped = c - t;
    }
    return float_json(wrapped(sense * mapped));
  }

  double distance(const Json& a, const Json& b, const std::string& where) const override {
    return std::abs(std::remainder(read(a, where) - read(b, where), m_period));
  }

  void describe(Json& field) const override {
    field["units"] = m_degrees ? "deg" : "rad";
    field["sense"] = m_clockwise ? "cw" : "ccw";
    field["period"] = m_period;
    if (m_wrap) {
      field["wrap"] = Json::array({m_wrap->first, m_wrap->second});
    }
  }

 private:
  double half_turn() const { return m_degrees ? 180.0 : std::numbers::pi; }

  static double read(const Json& value, const std::string& where) {
    return read_numbers(value, 1, where, "a number")[0];
  }

  double wrapped(double v) const { return wrap_angle(v, m_wrap); }

  bool m_degrees;
  bool m_clockwise;
  double m_period;
  std::optional<std::pair<double, double>> m_wrap;
};

std::shared_ptr<const FieldType> parse_planar_angle(Attributes& attributes) {
  const bool degrees = attributes.choice("units", {"rad", "deg"}, "rad") == "deg";
  const bool clockwise = attributes.choice("sense", {"ccw", "cw"}, "ccw") == "cw";
  const double turn = degrees ? 360.0 : 2.0 * std::numbers::pi;
  const double period = attributes.number("period").value_or(turn);
  if (!(period > 0) || !is_whole_multiple(turn / period)) {
    attributes.bad("period", "a whole fraction of the full turn (" + number_text(turn) + ", " +
                                 number_text(turn / 2) + ", ... in " +
                                 (degrees ? "degrees" : "radians") + ")");
  }
  const auto wrap = attributes.interval("wrap");
  if (wrap && !is_whole_multiple((wrap->second - wrap->first) / period)) {
    attributes.bad("wrap", "[lo, hi] with hi - lo a multiple of the period " + number_text(period) +
                               (degrees ? "" : " (pi is 3.141592653589793)"));
  }
  return std::make_shared<PlanarAngle>(degrees, clockwise, period, wrap);
}

}  // namespace

double wrap_angle(double v, const std::optional<std::pair<double, double>>& range) {
  if (!range) {
    return v;
  }
  const auto [lo, hi] = *range;
  double r = std::fmod(v - lo, hi - lo);
  if (r < 0) {
    r += hi - lo;
  }
  const double out = lo + r;
  return out >= hi ? lo : out;
}

FieldTypeInfo planar_angle_type() {
  return {"planar_angle",
          "an angle in the image plane, turned with the image (units=rad|deg, sense=ccw|cw, "
          "period=P, wrap=[lo,hi])",
          {"units", "sense", "period", "wrap"},
          parse_planar_angle};
}

}  // namespace eq::action
