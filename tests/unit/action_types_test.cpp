// The field types against independent oracles: hand-derived quarter turns, rotations computed
// here with std::cos and std::sin, Eigen's Rotation2D for angles.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "eq/action/field_type.hpp"
#include "eq/action/map_field.hpp"
#include "eq/action/schema.hpp"
#include "eq/error.hpp"
#include "eq/record.hpp"

namespace eq::action {
namespace {

// The value of /v after mapping {"v": value} with the field "/v=" + spec.
Json map_value(const std::string& spec, const Json& value, const Affine2& map) {
  const Schema schema = Schema::from_shorthands({"/v=" + spec});
  return schema.apply(Json{{"v", value}}, map)["v"];
}

void expect_pair(const Json& got, double x, double y) {
  ASSERT_TRUE(got.is_array() && got.size() == 2) << got.dump();
  EXPECT_TRUE(got[0].is_number_float() && got[1].is_number_float()) << got.dump();
  EXPECT_NEAR(got[0].get<double>(), x, 1e-12) << got.dump();
  EXPECT_NEAR(got[1].get<double>(), y, 1e-12) << got.dump();
}

// A 5x3 image padded to 5x5 at offset (0, 1), turned about the canvas centre (2, 2).
TransformRecord record_5x3(const char* group, int element) {
  OrbitSpec spec;
  spec.group = Group::parse(group);
  return make_record(spec, cv::Size(5, 3), element);
}

TEST(ActionPixel, QuarterTurnsOfAPaddedImageByHand) {
  // Input (x, y) lands on the canvas at (x, y + 1); offsets from (2, 2) are (x - 2, y - 1).
  for (int x = 0; x < 5; ++x) {
    for (int y = 0; y < 3; ++y) {
      const Json p = Json::array({x, y});
      // r^1, CCW: offset (u, v) -> (v, -u), so (x, y) -> (2 + y - 1, 2 - x + 2).
      expect_pair(map_value("pixel_point", p, record_5x3("C4", 1).to_canonical), y + 1, 4 - x);
      // r^2: (u, v) -> (-u, -v).
      expect_pair(map_value("pixel_point", p, record_5x3("C4", 2).to_canonical), 4 - x, 3 - y);
      // r^3: (u, v) -> (-v, u).
      expect_pair(map_value("pixel_point", p, record_5x3("C4", 3).to_canonical), 3 - y, x);
      // f mirrors x: (u, v) -> (-u, v).
      expect_pair(map_value("pixel_point", p, record_5x3("D4", 4).to_canonical), 4 - x, y + 1);
      // r^1 f: mirror, then turn: (u, v) -> (-u, v) -> (v, u).
      expect_pair(map_value("pixel_point", p, record_5x3("D4", 5).to_canonical), y + 1, x);
    }
  }
  // And back: canonical (u, v) under from_canonical of r^1 is the input (4 - v, u - 1).
  expect_pair(map_value("pixel_point", Json::array({3, 4}), record_5x3("C4", 1).from_canonical), 0,
              2);
}

TEST(ActionPixel, VectorsTurnWithoutTheShift) {
  const Affine2 r1 = record_5x3("C4", 1).to_canonical;
  expect_pair(map_value("pixel_vector", Json::array({2, 1}), r1), 1, -2);
  expect_pair(map_value("pixel_vector", Json::array({0, 0}), r1), 0, 0);
  expect_pair(map_value("pixel_vector", Json::array({2, 1}), record_5x3("D4", 4).to_canonical), -2,
              1);
  expect_pair(map_value("pixel_vector", Json::array({2, 1}), Affine2::translation(7, 9)), 2, 1);
}

TEST(ActionPixel, OrderYxIsRowThenColumn) {
  const Affine2 r1 = record_5x3("C4", 1).to_canonical;
  // [row, col] = [y, x] = [1, 3]: (x, y) = (3, 1) -> (2, 1), written [row, col] = [1, 2].
  expect_pair(map_value("pixel_point,order=yx", Json::array({1, 3}), r1), 1, 2);
  expect_pair(map_value("pixel_vector,order=yx", Json::array({1, 2}), r1), -2, 1);
}

TEST(ActionPixel, ARotationComputedHere) {
  const double t = 0.3;
  const double c = std::cos(t);
  const double s = std::sin(t);
  const double cx = 10.0;
  const double cy = 20.0;
  Eigen::Matrix<double, 2, 3> rows;
  // p' = centre + [[cos, sin], [-sin, cos]] (p - centre): CCW as displayed, y down.
  rows << c, s, cx - c * cx - s * cy, -s, c, cy + s * cx - c * cy;
  const Affine2 map = Affine2::from_rows(rows);
  const double x = 13.5;
  const double y = -4.0;
  expect_pair(map_value("pixel_point", Json::array({x, y}), map), cx + c * (x - cx) + s * (y - cy),
              cy - s * (x - cx) + c * (y - cy));
  expect_pair(map_value("pixel_vector", Json::array({x, y}), map), c * x + s * y, -s * x + c * y);
}

TEST(ActionPixel, IntegersBecomeFloatsAndShapesAreChecked) {
  const Json got = map_value("pixel_point", Json::array({1, 2}), Affine2());
  EXPECT_EQ(got.dump(), "[1.0,2.0]");
  const auto message = [](const std::string& spec, const Json& value) {
    try {
      map_value(spec, value, Affine2());
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(message("pixel_point", "abc"), "/v must be [x, y] numbers, not \"abc\"");
  EXPECT_EQ(message("pixel_point,order=yx", Json::array({1})),
            "/v must be [row, col] numbers, not [1]");
  EXPECT_EQ(message("pixel_vector", Json::array({1, true})),
            "/v must be [x, y] numbers, not [1,true]");
  EXPECT_EQ(message("pixel_point", Json::array({1, 2, 3})),
            "/v must be [x, y] numbers, not [1,2,3] (a \"slice\" picks 2 components of a longer "
            "array)");
  EXPECT_EQ(message("planar_angle", "1"), "/v must be a number, not \"1\"");
}

// The angle (CCW as displayed) of a pixel-space direction, y down.
double direction_angle(const Eigen::Vector2d& d) {
  return std::atan2(-d.y(), d.x());
}

// |a - b| modulo 2 pi.
double angle_gap(double a, double b) {
  return std::abs(std::remainder(a - b, 2 * std::numbers::pi));
}

TEST(ActionAngle, QuarterTurnsAndMirrorsByHand) {
  const double t = 0.25;
  const auto angle = [&](const char* group, int element) {
    return map_value("planar_angle", t, record_5x3(group, element).to_canonical).get<double>();
  };
  EXPECT_NEAR(angle("C4", 1), t + std::numbers::pi / 2, 1e-15);
  EXPECT_NEAR(angle("C4", 2), t - std::numbers::pi, 1e-15);  // a half turn moves [0, pi) down
  EXPECT_NEAR(angle("C4", 3), t - std::numbers::pi / 2, 1e-15);
  EXPECT_NEAR(angle("D4", 4), std::numbers::pi - t, 1e-15);       // f: right becomes left
  EXPECT_NEAR(angle("D4", 5), -std::numbers::pi / 2 - t, 1e-15);  // r f: right -> left -> down
  EXPECT_NEAR(angle("D4", 6), -t, 1e-15);                         // r^2 f mirrors y
  EXPECT_NEAR(angle("D4", 7), std::numbers::pi / 2 - t, 1e-15);
  EXPECT_NEAR(map_value("planar_angle", -0.5, record_5x3("C4", 2).to_canonical).get<double>(),
              std::numbers::pi - 0.5, 1e-15);
  EXPECT_EQ(map_value("planar_angle,units=deg", 30, record_5x3("C4", 1).to_canonical), 120.0);
  EXPECT_EQ(map_value("planar_angle,units=deg", 30, record_5x3("D4", 4).to_canonical), 150.0);
  EXPECT_EQ(map_value("planar_angle,units=deg,sense=cw", 30, record_5x3("C4", 1).to_canonical),
            -60.0);
}

TEST(ActionAngle, FollowsEigenRotation2D) {
  // Eigen's Rotation2D turns CCW in y-up coordinates; displayed CCW in y-down pixels is the same
  // turn seen through S = diag(1, -1).
  const Eigen::Matrix2d S = Eigen::Vector2d(1, -1).asDiagonal();
  for (double turn : {0.0, 0.4, 1.9, -2.2, std::numbers::pi / 2, 3.0}) {
    for (bool mirror : {false, true}) {
      Eigen::Matrix2d up = Eigen::Rotation2D<double>(turn).toRotationMatrix();
      if (mirror) {
        up = up * Eigen::Vector2d(-1, 1).asDiagonal();
      }
      const Affine2 map = Affine2::about(S * up * S, Eigen::Vector2d(3, 4));
      for (double t : {0.0, 0.7, -1.3, 2.9, 6.0}) {
        const double got = map_value("planar_angle", t, map).get<double>();
        // Proper: compose Rotation2Ds. Mirrored: the angle of the turned y-up direction.
        const Eigen::Vector2d dir_up = up * Eigen::Vector2d(std::cos(t), std::sin(t));
        const double expected =
            mirror ? std::atan2(dir_up.y(), dir_up.x())
                   : (Eigen::Rotation2D<double>(turn) * Eigen::Rotation2D<double>(t)).angle();
        EXPECT_LT(angle_gap(got, expected), 1e-12) << turn << " " << mirror << " " << t;
        const Eigen::Vector2d d = map.apply_vector(Eigen::Vector2d(std::cos(t), -std::sin(t)));
        EXPECT_LT(angle_gap(got, direction_angle(d)), 1e-12);
      }
    }
  }
}

TEST(ActionAngle, IsNotWrappedUnlessAsked) {
  const Affine2 r1 = record_5x3("C4", 1).to_canonical;
  EXPECT_NEAR(map_value("planar_angle", 3.0, r1).get<double>(), 3.0 + std::numbers::pi / 2, 1e-15);
  EXPECT_EQ(map_value("planar_angle,units=deg", 350, r1), 440.0);
  EXPECT_EQ(map_value("planar_angle,units=deg,wrap=[0,360]", 350, r1), 80.0);
  EXPECT_EQ(map_value("planar_angle,units=deg,wrap=[-180,180]", 100, r1), -170.0);
  EXPECT_EQ(map_value("planar_angle,units=deg,wrap=[-180,180]", 90, r1), -180.0);
  EXPECT_EQ(map_value("planar_angle,units=deg,period=180,wrap=[-90,90]", 10, r1), -80.0);
  const double w =
      map_value("planar_angle,wrap=[-3.141592653589793,3.141592653589793]", 3.0, r1).get<double>();
  EXPECT_NEAR(w, 3.0 + std::numbers::pi / 2 - 2 * std::numbers::pi, 1e-12);
}

TEST(ActionAngle, DistancesAreModuloThePeriod) {
  const auto gap = [](const std::string& spec, double a, double b) {
    const auto d = Schema::from_shorthands({"/v=" + spec}).compare(Json{{"v", a}}, Json{{"v", b}});
    EXPECT_EQ(d.size(), 1u);
    return d[0].distance;
  };
  EXPECT_NEAR(gap("planar_angle,units=deg", 350, 10), 20, 1e-12);
  EXPECT_NEAR(gap("planar_angle,units=deg", 10, 730), 0, 1e-12);
  EXPECT_NEAR(gap("planar_angle,units=deg,period=180", 170, -10), 0, 1e-12);
  EXPECT_NEAR(gap("planar_angle,units=deg,period=90", 10, 95), 5, 1e-12);
  EXPECT_NEAR(gap("planar_angle", 0.1, 2 * std::numbers::pi - 0.1), 0.2, 1e-12);
  EXPECT_NEAR(gap("planar_angle,sense=cw", 0.1, 0.4), 0.3, 1e-12);
}

TEST(ActionInvariant, PassesThroughAndCompares) {
  const Json value = Json::parse(R"({"deep": [1, "x", null]})");
  EXPECT_EQ(map_value("invariant", value, record_5x3("D4", 5).to_canonical), value);
  const auto gap = [](const Json& a, const Json& b) {
    return Schema::from_shorthands({"/v=invariant"}).compare(Json{{"v", a}}, Json{{"v", b}})[0];
  };
  EXPECT_EQ(gap(1, 1.0).distance, 0.0);
  EXPECT_EQ(gap(1, 0.25).distance, 0.75);
  EXPECT_EQ(gap("open", "close").distance, 1.0);
  EXPECT_EQ(gap("open", "open").distance, 0.0);
  EXPECT_EQ(gap(1, "1").distance, 1.0);
  EXPECT_EQ(gap(1, 1).unit, Unit::none);
  EXPECT_EQ(gap(1, 1).type, "invariant");
}

// Each unit of the audit, measured: hand-computed distances, not the types' own arithmetic.
TEST(ActionUnits, EveryTypeMeasuresInItsUnit) {
  const auto unit_of = [](const std::string& spec, const Json& value) {
    const auto d =
        Schema::from_shorthands({"/v=" + spec}).compare(Json{{"v", value}}, Json{{"v", value}});
    EXPECT_EQ(d.size(), 1u) << spec;
    EXPECT_EQ(d[0].distance, 0.0) << spec;
    return d[0].unit;
  };
  EXPECT_EQ(unit_of("pixel_point", Json::array({1, 2})), Unit::pixel);
  EXPECT_EQ(unit_of("pixel_vector", Json::array({1, 2})), Unit::pixel);
  EXPECT_EQ(unit_of("planar_angle", 0.5), Unit::radian);
  EXPECT_EQ(unit_of("planar_angle,units=deg", 30), Unit::degree);
  EXPECT_EQ(unit_of("world_point", Json::array({1, 2, 3})), Unit::world);
  EXPECT_EQ(unit_of("world_vector", Json::array({1, 2, 3})), Unit::world);
  EXPECT_EQ(unit_of("quaternion", Json::array({0, 0, 0, 1})), Unit::radian);
  EXPECT_EQ(unit_of("map", Json::parse("[[0, 1], [2, 3]]")), Unit::map);
  EXPECT_EQ(unit_of("invariant", 1), Unit::none);
  EXPECT_EQ(unit_symbol(Unit::world), "world");
  EXPECT_EQ(unit_symbol(Unit::none), "");
}

TEST(ActionUnits, APoseMeasuresPositionAndOrientationApart) {
  const Schema schema = Schema::from_shorthands({"/p=pose,motion=tool_delta"});
  // 3-4-5 in position; a quarter turn about z between the orientations (xyzw).
  const double h = std::sqrt(0.5);
  const auto d = schema.compare(Json{{"p", {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0}}},
                                Json{{"p", {3.0, 4.0, 0.0, 0.0, 0.0, h, h}}});
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0].part, "position");
  EXPECT_EQ(d[0].unit, Unit::world);
  EXPECT_NEAR(d[0].distance, 5.0, 1e-12);
  EXPECT_EQ(d[0].label(), "/p (position)");
  EXPECT_EQ(d[1].part, "orientation");
  EXPECT_EQ(d[1].unit, Unit::radian);
  EXPECT_NEAR(d[1].distance, std::numbers::pi / 2, 1e-9);
}

TEST(ActionUnits, MapsAreComparedRelativeToTheExpectedRangeWithSlackWhenInterpolated) {
  const Schema schema = Schema::from_shorthands({"/m=map"});
  const auto gap = [&](const char* found, const char* expected, bool exact) {
    const auto d = schema.compare(Json{{"m", Json::parse(found)}},
                                  Json{{"m", Json::parse(expected)}}, Comparison{exact});
    EXPECT_EQ(d.size(), 1u);
    return d[0].distance;
  };
  // Range 4 (from 0 to 4); the largest difference is 1 at [0][1]: 1/4.
  EXPECT_DOUBLE_EQ(
      gap("[[0, 1, 0], [0, 0, 0], [0, 0, 4]]", "[[0, 0, 0], [0, 0, 0], [0, 0, 4]]", true), 0.25);
  // The peak moved by one pixel: a full range apart exactly, within the slack interpolated.
  const char* peak = "[[0, 0, 0, 0], [0, 2, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]]";
  const char* moved = "[[0, 0, 0, 0], [0, 0, 2, 0], [0, 0, 0, 0], [0, 0, 0, 0]]";
  EXPECT_DOUBLE_EQ(gap(moved, peak, true), 1.0);
  EXPECT_DOUBLE_EQ(gap(moved, peak, false), 0.0);
  // Moved by two pixels it is a violation either way: the found peak is 2 above its
  // neighbourhood's highest value (0) in a map of range 2.
  const char* far = "[[0, 0, 0, 0], [0, 0, 0, 2], [0, 0, 0, 0], [0, 0, 0, 0]]";
  EXPECT_DOUBLE_EQ(gap(far, peak, false), 1.0);
  // Both ways: a peak that vanished is as wrong as one in the wrong place.
  const char* flat = "[[0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]]";
  EXPECT_DOUBLE_EQ(gap(flat, peak, false), 1.0);
  EXPECT_DOUBLE_EQ(gap(flat, peak, true), 1.0);
  // A constant expected map has no range: the difference itself.
  EXPECT_DOUBLE_EQ(gap("[[0.5, 0.5]]", "[[0.25, 0.25]]", true), 0.25);
  // Channels (hwc) are compared one by one, against the range over all of them.
  EXPECT_DOUBLE_EQ(gap("[[[0, 1], [0, 4]]]", "[[[0, 0], [0, 4]]]", true), 0.25);
}

// A 2x3 frame moved one column right onto a 4x3 canvas covers columns 1 and 2; a half-pixel
// move covers only the pixels bilinear sampling reads wholly from the frame.
TEST(ActionUnits, MapCoverageMarksWhereTheSourceShows) {
  const Affine2 move = Affine2::translation(1, 0);
  const cv::Mat c = map_coverage(move, {2, 3}, {4, 3});
  for (int y = 0; y < 3; ++y) {
    EXPECT_EQ(c.at<uchar>(y, 0), 0);
    EXPECT_EQ(c.at<uchar>(y, 1), 255);
    EXPECT_EQ(c.at<uchar>(y, 2), 255);
    EXPECT_EQ(c.at<uchar>(y, 3), 0);
  }
  const Affine2 half = Affine2::translation(0.5, 0);
  const cv::Mat h = map_coverage(half, {2, 3}, {4, 3});
  EXPECT_EQ(h.at<uchar>(0, 0), 0);
  EXPECT_EQ(h.at<uchar>(0, 1), 255);  // source x 0.5
  EXPECT_EQ(h.at<uchar>(0, 2), 0);    // source x 1.5: mixes the fill
}

TEST(ActionUnits, MapsAreComparedOnlyWhereTheCoverageSays) {
  const Schema schema = Schema::from_shorthands({"/m=map"});
  const Json found = Json::parse(R"({"m": [[0.5, 1, 0.5], [0.5, 0, 0.5]]})");
  const Json expected = Json::parse(R"({"m": [[0, 1, 0], [0, 0, 0]]})");  // fill at the sides
  EXPECT_DOUBLE_EQ(schema.compare(found, expected, Comparison{true})[0].distance, 0.5);
  cv::Mat middle(2, 3, CV_8U, cv::Scalar(0));
  middle.col(1).setTo(255);
  EXPECT_DOUBLE_EQ(schema.compare(found, expected, Comparison{true, &middle})[0].distance, 0.0);
  const Json wrong = Json::parse(R"({"m": [[0.5, 0, 0.5], [0.5, 1, 0.5]]})");
  EXPECT_DOUBLE_EQ(schema.compare(wrong, expected, Comparison{true, &middle})[0].distance, 1.0);
  const cv::Mat none(2, 3, CV_8U, cv::Scalar(0));
  EXPECT_DOUBLE_EQ(schema.compare(wrong, expected, Comparison{true, &none})[0].distance, 0.0);
}

TEST(ActionFieldTypes, RegistryListsEveryType) {
  EXPECT_EQ(field_type_names(),
            (std::vector<std::string>{"pixel_point", "pixel_vector", "planar_angle", "world_point",
                                      "world_vector", "yaw", "quaternion", "axis_angle", "euler",
                                      "rotation_matrix", "pose", "map", "invariant"}));
  EXPECT_EQ(find_field_type("planar_angle", "here").attributes,
            (std::vector<std::string>{"units", "sense", "period", "wrap"}));
  try {
    find_field_type("pixel_piont", "the field /v");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "the field /v: unknown field type 'pixel_piont' (did you mean 'pixel_point'?); the "
              "types are pixel_point, pixel_vector, planar_angle, world_point, world_vector, yaw, "
              "quaternion, axis_angle, euler, rotation_matrix, pose, map, invariant");
  }
}

}  // namespace
}  // namespace eq::action
