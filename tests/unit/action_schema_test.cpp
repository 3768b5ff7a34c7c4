#include "eq/action/schema.hpp"

#include <gtest/gtest.h>

#include "test_support.hpp"

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <functional>

#include "eq/action/shorthand.hpp"
#include "eq/error.hpp"

namespace eq::action {
namespace {

using eq::test::error_of;

Schema parse_schema(const char* text) {
  return Schema::from_json(Json::parse(text));
}

// C4 element 1 on a 4x4 image: (x, y) -> (y, 3 - x).
Affine2 quarter_turn() {
  Eigen::Matrix<double, 2, 3> rows;
  rows << 0, 1, 0, -1, 0, 3;
  return Affine2::from_rows(rows);
}

TEST(ActionSchema, MapsNamedFieldsAndKeepsEverythingElse) {
  const Schema schema = parse_schema(R"({"fields": [
      {"path": "/pick", "type": "pixel_point"},
      {"path": "/place", "type": "pixel_point", "order": "yx"},
      {"path": "/push", "type": "pixel_vector"},
      {"path": "/angle", "type": "planar_angle", "units": "deg"},
      {"path": "/steps/*/xy", "type": "pixel_point"},
      {"path": "/gripper", "type": "invariant"}]})");
  const Json action = Json::parse(
      R"({"zeta": 1, "pick": [1, 0], "place": [0, 1], "push": [1, 0], "angle": 90,
          "steps": [{"xy": [0, 0], "t": 0}, {"xy": [3, 3], "t": 1}], "gripper": "open",
          "alpha": {"pick": [1, 0]}})");
  const Json out = schema.apply(action, quarter_turn());
  EXPECT_EQ(out.dump(),
            R"({"zeta":1,"pick":[0.0,2.0],"place":[2.0,0.0],"push":[0.0,-1.0],"angle":180.0,)"
            R"("steps":[{"xy":[0.0,3.0],"t":0},{"xy":[3.0,0.0],"t":1}],"gripper":"open",)"
            R"("alpha":{"pick":[1,0]}})");
}

TEST(ActionSchema, SlicesPickComponentsOfAFlatArray) {
  const Schema schema = parse_schema(R"({"fields": [
      {"path": "/a", "type": "pixel_point", "slice": [0, 2]},
      {"path": "/a", "type": "planar_angle", "slice": [2, 3]},
      {"path": "/a", "type": "invariant", "slice": [3, 4]}]})");
  const Json out = schema.apply(Json::parse(R"({"a": [1, 0, 0.5, 1, "tail"]})"), quarter_turn());
  EXPECT_EQ(out["a"][0], 0.0);
  EXPECT_EQ(out["a"][1], 2.0);
  EXPECT_NEAR(out["a"][2].get<double>(), 0.5 + std::acos(-1.0) / 2, 1e-15);
  EXPECT_EQ(out["a"][3].dump(), "1");
  EXPECT_EQ(out["a"][4], "tail");
  const auto d = schema.compare(Json::parse(R"({"a": [0, 0, 0.5, 1]})"),
                                Json::parse(R"({"a": [3, 4, 0.25, 0]})"));
  ASSERT_EQ(d.size(), 3u);
  EXPECT_EQ(d[0].path, "/a[0:2]");
  EXPECT_EQ(d[0].unit, Unit::pixel);
  EXPECT_DOUBLE_EQ(d[0].distance, 5.0);
  EXPECT_EQ(d[1].path, "/a[2:3]");
  EXPECT_EQ(d[1].unit, Unit::radian);
  EXPECT_DOUBLE_EQ(d[1].distance, 0.25);
  EXPECT_EQ(d[2].type, "invariant");
  EXPECT_DOUBLE_EQ(d[2].distance, 1.0);
  EXPECT_EQ(error_of([&] { schema.apply(Json::parse(R"({"a": [1, 2]})"), Affine2()); }),
            "/a must be an array of at least 3 components (\"slice\": [2, 3]), not [1,2]");
}

TEST(ActionSchema, MapsTheWholeDocument) {
  const Json out =
      Schema::from_shorthands({"=pixel_point"}).apply(Json::array({1, 0}), quarter_turn());
  EXPECT_EQ(out.dump(), "[0.0,2.0]");
  EXPECT_EQ(error_of([] { Schema::from_shorthands({"=pixel_point"}).apply("x", Affine2()); }),
            "the action must be [x, y] numbers, not \"x\"");
}

TEST(ActionSchema, ComparesPerConcreteField) {
  const Schema schema = Schema::from_shorthands({"/s/*=pixel_point", "/g=invariant"});
  const auto d = schema.compare(Json::parse(R"({"s": [[0, 0], [1, 1]], "g": 1})"),
                                Json::parse(R"({"s": [[3, 4], [1, 1]], "g": 0.5})"));
  ASSERT_EQ(d.size(), 3u);
  EXPECT_EQ(d[0].path, "/s/0");
  EXPECT_DOUBLE_EQ(d[0].distance, 5.0);
  EXPECT_EQ(d[1].path, "/s/1");
  EXPECT_DOUBLE_EQ(d[1].distance, 0.0);
  EXPECT_DOUBLE_EQ(d[2].distance, 0.5);
  EXPECT_EQ(error_of([&] {
              schema.compare(Json::parse(R"({"s": [[0, 0]], "g": 1})"),
                             Json::parse(R"({"s": [[0, 0], [1, 1]], "g": 1})"));
            }),
            "the first action has no /s/1 (/s is an array of 1 element)");
  EXPECT_EQ(error_of([&] {
              schema.compare(Json::parse(R"({"s": [], "g": 1})"), Json::parse(R"({"s": []})"));
            }),
            "the second action has no /g");
}

TEST(ActionSchema, NamesBadFields) {
  EXPECT_EQ(error_of([] { parse_schema(R"([1])"); }),
            "the schema must be a JSON object {\"fields\": [...]}, not [1]");
  EXPECT_EQ(error_of([] { parse_schema(R"({"field": []})"); }),
            "the schema has an unknown key \"field\" (did you mean 'fields'?)");
  EXPECT_EQ(error_of([] { parse_schema(R"({})"); }), "the schema has no \"fields\"");
  EXPECT_EQ(error_of([] { parse_schema(R"({"fields": [{"type": "invariant"}]})"); }),
            "the schema field 1 has no \"path\"");
  EXPECT_EQ(error_of([] { parse_schema(R"({"fields": [{"path": "/a"}]})"); }),
            "the schema field 1 (/a) has no \"type\"");
  EXPECT_EQ(error_of([] { parse_schema(R"({"fields": [{"path": "a", "type": "invariant"}]})"); }),
            "the schema field 1 (a): the pointer 'a' must start with '/' (did you mean '/a'?)");
  EXPECT_EQ(
      error_of([] { parse_schema(R"({"fields": [{"path": "/a", "type": "pixel_piont"}]})"); }),
      "the schema field 1 (/a): unknown field type 'pixel_piont' (did you mean "
      "'pixel_point'?); the types are pixel_point, pixel_vector, planar_angle, world_point, "
      "world_vector, yaw, quaternion, axis_angle, euler, rotation_matrix, pose, map, invariant");
  EXPECT_EQ(error_of([] { Schema::from_shorthands({"/a=planar_angle,unit=deg"}); }),
            "the field '/a=planar_angle,unit=deg': planar_angle has no attribute \"unit\" (did you "
            "mean 'units'?)");
  EXPECT_EQ(error_of([] { Schema::from_shorthands({"/a=planar_angle,units=grad"}); }),
            "the field '/a=planar_angle,units=grad': \"units\" must be \"rad\" or \"deg\", not "
            "\"grad\" (did you mean 'rad'?)");
  EXPECT_EQ(error_of([] { Schema::from_shorthands({"/a=pixel_point,order=xz"}); }),
            "the field '/a=pixel_point,order=xz': \"order\" must be \"xy\" or \"yx\", not \"xz\" "
            "(did you mean 'xy'?)");
  EXPECT_EQ(error_of([] { Schema::from_shorthands({"/a=pixel_point,slice=[0,3]"}); }),
            "the field '/a=pixel_point,slice=[0,3]': \"slice\" must be [begin, begin + 2] (a "
            "pixel_point has 2 components), not [0,3]");
  EXPECT_EQ(error_of([] { Schema::from_shorthands({"/a=invariant,slice=[2,1]"}); }),
            "the field '/a=invariant,slice=[2,1]': \"slice\" must be [begin, end] in integers with "
            "0 <= begin < end, not [2,1]");
  EXPECT_NE(error_of([] {
              Schema::from_shorthands({"/a=planar_angle,units=deg,period=7"});
            }).find("\"period\" must be a whole fraction of the full turn (360.0, 180.0"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              Schema::from_shorthands({"/a=planar_angle,units=deg,wrap=[0,180]"});
            }).find("\"wrap\" must be [lo, hi] with hi - lo a multiple of the period 360.0"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              Schema::from_shorthands({"/a=planar_angle,wrap=[1,1]"});
            }).find("\"wrap\" must be [lo, hi] in numbers with lo < hi, not [1,1]"),
            std::string::npos);
}

TEST(ActionSchema, RefusesToMapAValueTwice) {
  const Json action = Json::parse(R"({"s": [[0, 0], [1, 1]], "f": [1, 2, 3]})");
  const auto conflict = [&](std::vector<std::string> fields) {
    return error_of([&] { Schema::from_shorthands(fields).apply(action, Affine2()); });
  };
  EXPECT_EQ(conflict({"/s/*=pixel_point", "/s/1=pixel_point"}),
            "two fields of the schema name the same value, /s/1 and /s/1; it would be mapped "
            "twice");
  EXPECT_EQ(conflict({"/s=invariant", "/s/0=pixel_point"}),
            "two fields of the schema name the same value, /s and /s/0; it would be mapped twice");
  EXPECT_EQ(conflict({"/s/0=pixel_point", "/s=invariant"}),
            "two fields of the schema name the same value, /s/0 and /s; it would be mapped twice");
  EXPECT_EQ(conflict({"/f=pixel_point,slice=[0,2]", "/f=pixel_vector,slice=[1,3]"}),
            "two fields of the schema name the same value, /f[0:2] and /f[1:3]; it would be "
            "mapped twice");
  EXPECT_EQ(conflict({"/f=pixel_point,slice=[0,2]", "/f=planar_angle,slice=[2,3]"}), "(no error)");
}

TEST(ActionSchema, WritesItselfOut) {
  const Schema schema = Schema::from_shorthands({"/a~1b=pixel_point,order=yx",
                                                 "/t=planar_angle,units=deg,wrap=[-180,180]",
                                                 "/f=invariant,slice=[1,2]"});
  const Json expected = Json::parse(R"({"fields": [
      {"path": "/a~1b", "type": "pixel_point", "order": "yx"},
      {"path": "/t", "type": "planar_angle", "units": "deg", "sense": "ccw", "period": 360.0,
       "wrap": [-180.0, 180.0]},
      {"path": "/f", "type": "invariant", "slice": [1, 2]}]})");
  EXPECT_EQ(schema.to_json(), expected);
  EXPECT_EQ(Schema::from_json(schema.to_json()).to_json(), expected);
}

TEST(ActionSchema, ReadsArgumentsInlineOrFromFiles) {
  EXPECT_EQ(Schema::from_argument(R"( {"fields": [{"path": "/p", "type": "pixel_point"}]})")
                .fields()
                .size(),
            1u);
  EXPECT_NE(error_of([] {
              Schema::from_argument("{\"fields\": [");
            }).find("the inline schema is not valid JSON: parse error"),
            std::string::npos);
  const auto path = std::filesystem::temp_directory_path() /
                    ("eq_action_schema_" + std::to_string(::getpid()) + ".json");
  std::ofstream(path) << R"({"name": "test", "fields": [{"path": "/p", "type": "planar_angle",
                              "units": "rad"}, {"path": "/p", "type": "nope"}]})";
  EXPECT_EQ(error_of([&] { Schema::from_argument(path.string()); }),
            "the schema '" + path.string() +
                "' field 2 (/p): unknown field type 'nope' (did you mean 'pose'?); the types are "
                "pixel_point, pixel_vector, planar_angle, world_point, world_vector, yaw, "
                "quaternion, axis_angle, euler, rotation_matrix, pose, map, invariant");
  std::filesystem::remove(path);
  EXPECT_EQ(error_of([&] { Schema::from_argument(path.string()); }),
            "cannot open the schema '" + path.string() + "': No such file or directory");
}

TEST(ActionSchema, AppendsAndCombines) {
  Schema schema = parse_schema(R"({"fields": [{"path": "/a", "type": "pixel_point"}]})");
  EXPECT_FALSE(schema.empty());
  schema.append(Schema::from_shorthands({"/b=invariant"}));
  ASSERT_EQ(schema.fields().size(), 2u);
  EXPECT_EQ(schema.fields()[1].type, "invariant");
  EXPECT_TRUE(Schema().empty());
}

TEST(ActionShorthand, SplitsAtTopLevelCommas) {
  EXPECT_EQ(parse_shorthand("/angle=planar_angle,units=deg,wrap=[-180,180],period=90"),
            Json::parse(R"({"path": "/angle", "type": "planar_angle", "units": "deg",
                            "wrap": [-180, 180], "period": 90})"));
  EXPECT_EQ(parse_shorthand("/a,b=invariant"),
            Json::parse(R"({"path": "/a,b", "type": "invariant"})"));
  EXPECT_EQ(parse_shorthand("/a=pixel_point,order=\"yx\""),
            Json::parse(R"({"path": "/a", "type": "pixel_point", "order": "yx"})"));
  EXPECT_EQ(parse_shorthand("=invariant")["path"], "");
  EXPECT_EQ(error_of([] { parse_shorthand("/a"); }),
            "the field '/a' must be POINTER=TYPE[,key=value...], e.g. /pick=pixel_point");
  EXPECT_EQ(error_of([] { parse_shorthand("/a="); }), "the field '/a=' has no type after '='");
  EXPECT_EQ(error_of([] { parse_shorthand("/a=invariant,x"); }),
            "the field '/a=invariant,x': 'x' must be key=value");
  EXPECT_EQ(error_of([] { parse_shorthand("/a=invariant,x=1,x=2"); }),
            "the field '/a=invariant,x=1,x=2' gives \"x\" twice");
}

}  // namespace
}  // namespace eq::action
