// Properties of the action layer over random actions and random elements of C4, C8, D4 and D8:
// round trips, composition, angles that follow their direction vectors, units, orders, wraps.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "eq/action/schema.hpp"
#include "eq/record.hpp"

namespace eq::action {
namespace {

const Schema& property_schema() {
  static const Schema s = Schema::from_json(Json::parse(R"({"fields": [
      {"path": "/pick", "type": "pixel_point"},
      {"path": "/place", "type": "pixel_point", "order": "yx"},
      {"path": "/push", "type": "pixel_vector"},
      {"path": "/theta", "type": "planar_angle"},
      {"path": "/yaw", "type": "planar_angle", "units": "deg", "sense": "cw", "period": 180},
      {"path": "/steps/*/xy", "type": "pixel_point"},
      {"path": "/flat", "type": "pixel_point", "slice": [0, 2]},
      {"path": "/flat", "type": "planar_angle", "slice": [2, 3]},
      {"path": "/flat", "type": "invariant", "slice": [3, 4]},
      {"path": "/gripper", "type": "invariant"}]})"));
  return s;
}

class Random {
 public:
  explicit Random(unsigned seed) : m_engine(seed) {}

  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<>(lo, hi)(m_engine);
  }
  int integer(int lo, int hi) { return std::uniform_int_distribution<>(lo, hi)(m_engine); }
  Json pixel() {
    return integer(0, 1) ? Json::array({integer(0, 40), integer(0, 40)})
                         : Json::array({uniform(-5, 45), uniform(-5, 45)});
  }

  Json action() {
    Json steps = Json::array();
    for (int i = integer(0, 4); i > 0; --i) {
      steps.push_back({{"xy", pixel()}, {"t", i}});
    }
    return {{"pick", pixel()},
            {"note", "keep me"},
            {"place", pixel()},
            {"push", pixel()},
            {"theta", uniform(-7, 7)},
            {"yaw", uniform(-400, 400)},
            {"steps", steps},
            {"flat", {uniform(0, 30), uniform(0, 30), uniform(-4, 4), 1}},
            {"gripper", integer(0, 1) ? Json("open") : Json(0.5)}};
  }

  // A random element's to_canonical for a random input size.
  TransformRecord record() {
    static const char* const kGroups[] = {"C4", "C8", "D4", "D8"};
    OrbitSpec spec;
    spec.group = Group::parse(kGroups[integer(0, 3)]);
    const cv::Size size(integer(1, 40), integer(1, 40));
    return make_record(spec, size, integer(0, spec.group.order() - 1));
  }

 private:
  std::mt19937 m_engine;
};

// The largest difference between two JSON documents of the same shape, over numbers; any other
// difference fails the test.
double numeric_gap(const Json& a, const Json& b) {
  if (a.is_number() && b.is_number()) {
    return std::abs(a.get<double>() - b.get<double>());
  }
  EXPECT_EQ(a.type(), b.type()) << a.dump() << " vs " << b.dump();
  if (a.type() != b.type()) {
    return INFINITY;
  }
  double gap = 0;
  if (a.is_array()) {
    EXPECT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
      gap = std::max(gap, numeric_gap(a[i], b[i]));
    }
  } else if (a.is_object()) {
    auto ib = b.begin();
    for (auto ia = a.begin(); ia != a.end() && ib != b.end(); ++ia, ++ib) {
      EXPECT_EQ(ia.key(), ib.key());  // same keys in the same order
      gap = std::max(gap, numeric_gap(ia.value(), ib.value()));
    }
  } else {
    EXPECT_EQ(a, b);
  }
  return gap;
}

double worst_distance(const Json& a, const Json& b) {
  double worst = 0;
  for (const auto& d : property_schema().compare(a, b)) {
    worst = std::max(worst, d.distance);
  }
  return worst;
}

TEST(ActionProperty, MapThenInverseIsTheIdentity) {
  Random random(1);
  for (int trial = 0; trial < 500; ++trial) {
    const Json a = random.action();
    const TransformRecord r = random.record();
    const Json canonical = property_schema().apply(a, r.to_canonical);
    EXPECT_LT(numeric_gap(property_schema().apply(canonical, r.from_canonical), a), 1e-12)
        << a.dump();
    EXPECT_LT(numeric_gap(property_schema().apply(property_schema().apply(a, r.from_canonical),
                                                  r.to_canonical),
                          a),
              1e-12);
    EXPECT_EQ(canonical["note"], "keep me");
    EXPECT_EQ(canonical["gripper"], a["gripper"]);
  }
}

TEST(ActionProperty, MappingTwiceIsMappingByTheProduct) {
  Random random(2);
  for (const char* name : {"C4", "C8", "D4", "D8"}) {
    const Group group = Group::parse(name);
    const Eigen::Vector2d centre(random.uniform(0, 20), random.uniform(0, 20));
    for (int g = 0; g < group.order(); ++g) {
      for (int h = 0; h < group.order(); ++h) {
        const Json a = random.action();
        const Affine2 first = Affine2::about(group.linear(g), centre);
        const Affine2 second = Affine2::about(group.linear(h), centre);
        const Affine2 product = Affine2::about(group.linear(group.compose(h, g)), centre);
        const Json twice = property_schema().apply(property_schema().apply(a, first), second);
        EXPECT_LT(worst_distance(twice, property_schema().apply(a, product)), 1e-9)
            << name << g << h;
        EXPECT_LT(worst_distance(twice, property_schema().apply(a, second * first)), 1e-9);
      }
    }
  }
}

TEST(ActionProperty, AnglesFollowTheirDirectionVectors) {
  Random random(3);
  const Schema angle = Schema::from_shorthands({"/t=planar_angle"});
  for (int trial = 0; trial < 500; ++trial) {
    const double t = random.uniform(-10, 10);
    const Affine2 map = random.record().from_canonical;
    const double got = angle.apply(Json{{"t", t}}, map)["t"].get<double>();
    const Eigen::Vector2d d = map.apply_vector(Eigen::Vector2d(std::cos(t), -std::sin(t)));
    EXPECT_LT(std::abs(std::remainder(got - std::atan2(-d.y(), d.x()), 2 * std::numbers::pi)),
              1e-12);
  }
}

TEST(ActionProperty, DegreesRadiansSensesAndOrdersAgree) {
  Random random(4);
  const Schema s = Schema::from_shorthands({"/rad=planar_angle", "/deg=planar_angle,units=deg",
                                            "/cw=planar_angle,sense=cw", "/xy=pixel_point",
                                            "/yx=pixel_point,order=yx", "/vxy=pixel_vector",
                                            "/vyx=pixel_vector,order=yx"});
  for (int trial = 0; trial < 500; ++trial) {
    const double t = random.uniform(-10, 10);
    const Json p = random.pixel();
    const Json swapped = Json::array({p[1], p[0]});
    const Json out = s.apply({{"rad", t},
                              {"deg", t * 180 / std::numbers::pi},
                              {"cw", -t},
                              {"xy", p},
                              {"yx", swapped},
                              {"vxy", p},
                              {"vyx", swapped}},
                             random.record().from_canonical);
    const double rad = out["rad"].get<double>();
    EXPECT_LT(
        std::abs(std::remainder(out["deg"].get<double>() - rad * 180 / std::numbers::pi, 360)),
        1e-9);
    EXPECT_NEAR(out["cw"].get<double>(), -rad, 1e-12);
    EXPECT_EQ(out["yx"], Json::array({out["xy"][1], out["xy"][0]}));
    EXPECT_EQ(out["vyx"], Json::array({out["vxy"][1], out["vxy"][0]}));
  }
}

TEST(ActionProperty, WrapsIntoTheIntervalOnlyWhenAsked) {
  Random random(5);
  const Schema s = Schema::from_shorthands(
      {"/free=planar_angle,units=deg", "/wrapped=planar_angle,units=deg,wrap=[-180,180]",
       "/half=planar_angle,units=deg,period=180,wrap=[0,180]"});
  for (int trial = 0; trial < 500; ++trial) {
    const double t = random.uniform(-1000, 1000);
    const Json out =
        s.apply({{"free", t}, {"wrapped", t}, {"half", t}}, random.record().to_canonical);
    const double free = out["free"].get<double>();
    const double wrapped = out["wrapped"].get<double>();
    const double half = out["half"].get<double>();
    EXPECT_GE(wrapped, -180);
    EXPECT_LT(wrapped, 180);
    EXPECT_GE(half, 0);
    EXPECT_LT(half, 180);
    EXPECT_LT(std::abs(std::remainder(free - wrapped, 360)), 1e-9);
    EXPECT_LT(std::abs(std::remainder(free - half, 180)), 1e-9);
  }
}

}  // namespace
}  // namespace eq::action
