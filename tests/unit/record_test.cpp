// The transform record: JSON round trip, pass-through of unknown keys, validation that names
// the offending key, and composition of records as matrix products.
#include "eq/record.hpp"

#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "eq/canon.hpp"
#include "eq/error.hpp"
#include "eq/score/moments.hpp"
#include "test_support.hpp"

namespace eq {
namespace {

using nlohmann::json;

std::vector<TransformRecord> sample_records() {
  std::vector<TransformRecord> out;
  struct Case {
    const char* group;
    CanvasPolicy canvas;
    double fill;
    Interpolation interpolation;
    bool disk;
    cv::Size size;
  };
  const Case cases[] = {
      {"C4", CanvasPolicy::square, 0.0, Interpolation::bilinear, false, {13, 8}},
      {"D4", CanvasPolicy::keep, 17.5, Interpolation::nearest, false, {9, 5}},
      {"C8", CanvasPolicy::diagonal, 3.0, Interpolation::bilinear, true, {7, 11}},
      {"D12", CanvasPolicy::square, 0.0, Interpolation::nearest, true, {20, 20}},
      {"C1", CanvasPolicy::square, 0.0, Interpolation::bilinear, false, {3, 5}},
      {"D1", CanvasPolicy::keep, 1.0, Interpolation::bilinear, false, {1, 1}},
  };
  for (const Case& c : cases) {
    OrbitSpec spec = test::make_spec(c.group, c.canvas, c.fill, c.disk);
    spec.interpolation = c.interpolation;
    const cv::Mat image = test::random_image(c.size, CV_8UC3, unsigned(c.size.area()));
    const Orbit orbit(image, spec);
    const std::vector<double> scores = MomentsScorer().score(orbit);
    out.push_back(canonicalize(orbit, scores, "moments", kDefaultTieTolerance));
    for (int i = 0; i < orbit.size(); i += 3)
      out.push_back(make_record(spec, c.size, i));
  }
  return out;
}

void expect_same_record(const TransformRecord& a, const TransformRecord& b) {
  EXPECT_EQ(a.spec.group, b.spec.group);
  EXPECT_EQ(a.spec.canvas, b.spec.canvas);
  EXPECT_EQ(a.spec.fill, b.spec.fill);
  EXPECT_EQ(a.spec.interpolation, b.spec.interpolation);
  EXPECT_EQ(a.spec.disk_mask, b.spec.disk_mask);
  EXPECT_EQ(a.element, b.element);
  EXPECT_EQ(a.input_size, b.input_size);
  EXPECT_EQ(a.canonical_size, b.canonical_size);
  EXPECT_EQ(a.exact, b.exact);
  EXPECT_EQ(a.to_canonical.distance(b.to_canonical), 0.0);
  EXPECT_EQ(a.from_canonical.distance(b.from_canonical), 0.0);
  EXPECT_EQ(a.scorer, b.scorer);
  EXPECT_EQ(a.scores, b.scores);
  EXPECT_EQ(a.margin, b.margin);
  EXPECT_EQ(a.ambiguous, b.ambiguous);
  EXPECT_EQ(a.tie_tolerance, b.tie_tolerance);
  EXPECT_EQ(a.extra, b.extra);
}

TEST(Record, JsonRoundTrip) {
  for (const TransformRecord& r : sample_records()) {
    SCOPED_TRACE(to_json(r).dump());
    const json j = to_json(r);
    expect_same_record(record_from_json(j), r);
    // Through text, as the tools write and read it.
    const TransformRecord back = record_from_json(parse_json(j.dump(), "test"));
    expect_same_record(back, r);
    EXPECT_EQ(to_json(back), j);
  }
}

TEST(Record, JsonFieldsMatchTheConventions) {
  const Group d4 = Group::parse("D4");
  for (int i = 0; i < 8; ++i) {
    const OrbitSpec spec = test::make_spec("D4");
    const json j = to_json(make_record(spec, {6, 4}, i));
    EXPECT_EQ(j["group"], "D4");
    EXPECT_EQ(j["element"], i);
    EXPECT_EQ(j["g_est"], d4.inverse(i));
    EXPECT_EQ(j["mirror"], i >= 4);
    EXPECT_NEAR(j["angle"].get<double>(), std::numbers::pi / 2 * (i % 4), 1e-15);
    EXPECT_EQ(j["angle_deg"], 90.0 * (i % 4));
    EXPECT_EQ(j["input_size"], json::array({6, 4}));
    EXPECT_EQ(j["canonical_size"], json::array({6, 6}));
    EXPECT_EQ(j["canvas"], "square");
    EXPECT_EQ(j["exact"], true);
    EXPECT_TRUE(j["margin"].is_null());
    // to_canonical: the oracle's point map of the input corner (0, 0) (canvas offset (0, 1)).
    const test::OracleElement e = test::oracle_decompose(d4, i);
    const auto q = test::oracle_map_point({6, 6}, e.mirror, e.quarter_turns, {0, 1});
    ASSERT_TRUE(q);
    EXPECT_EQ(j["to_canonical"][0][2], q->x);
    EXPECT_EQ(j["to_canonical"][1][2], q->y);
  }
  for (const char* key :
       {"group",         "element",    "g_est",          "angle",        "angle_deg",
        "mirror",        "input_size", "canonical_size", "canvas",       "fill",
        "interpolation", "disk_mask",  "exact",          "to_canonical", "from_canonical",
        "scorer",        "scores",     "margin",         "ambiguous",    "tie_tolerance"}) {
    EXPECT_TRUE(to_json(sample_records()[0]).contains(key)) << key;
  }
}

TEST(Record, UnknownKeysArePassedThrough) {
  json j = to_json(sample_records()[0]);
  j["frame"] = 12;
  j["image"] = "obs/0001.png";
  j["nested"] = {{"a", json::array({1, 2.5, "x", nullptr})}, {"b", {{"c", false}}}};
  j["zzz_unicode"] = "\xc3\xa9t\xc3\xa9";
  const TransformRecord r = record_from_json(j);
  EXPECT_EQ(r.extra.size(), 4u);
  EXPECT_EQ(r.extra["frame"], 12);
  EXPECT_EQ(r.extra["nested"], j["nested"]);
  const json back = to_json(r);
  EXPECT_EQ(back, j);
  // Extra keys never shadow the record's own fields.
  TransformRecord shadow = r;
  shadow.extra["element"] = 99;
  EXPECT_EQ(to_json(shadow)["element"], r.element);
}

void expect_rejected(const json& j, const std::string& key) {
  try {
    record_from_json(j);
    ADD_FAILURE() << "accepted a record with a bad \"" << key << "\": " << j.dump();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(key), std::string::npos)
        << "message does not name \"" << key << "\": " << e.what();
  }
}

TEST(Record, MistypedOptionalKeysAreRefused) {
  const json good = to_json(sample_records()[0]);
  for (const auto& [key, value] :
       std::vector<std::pair<std::string, json>>{{"ambiguous", "yes"},
                                                 {"margin", "0.5"},
                                                 {"tie_tolerance", true},
                                                 {"scorer", 3},
                                                 {"scores", json::array({1, "x"})},
                                                 {"g_est", 99},
                                                 {"mirror", "no"}}) {
    json j = good;
    j[key] = value;
    expect_rejected(j, key);
  }
}

TEST(Record, RejectsMissingRequiredKeysNamingThem) {
  const json good = to_json(sample_records()[0]);
  for (const char* key : {"group", "element", "canvas", "fill", "input_size", "canonical_size",
                          "exact", "to_canonical", "from_canonical"}) {
    json j = good;
    j.erase(key);
    expect_rejected(j, key);
  }
  // Keys with defaults may be left out.
  json j = good;
  for (const char* key : {"interpolation", "disk_mask", "scorer", "scores", "margin", "ambiguous",
                          "tie_tolerance", "g_est", "angle", "angle_deg", "mirror"}) {
    j.erase(key);
  }
  const TransformRecord r = record_from_json(j);
  EXPECT_EQ(r.spec.interpolation, Interpolation::bilinear);
  EXPECT_FALSE(r.spec.disk_mask);
  EXPECT_TRUE(r.scores.empty());
  expect_rejected(json::array({1, 2}), "object");
  expect_rejected(json("C4"), "object");
}

TEST(Record, RejectsMistypedKeysNamingThem) {
  const json good = to_json(sample_records()[0]);  // a C4 record
  const std::vector<std::pair<std::string, json>> bad = {
      {"group", 4},
      {"group", "X4"},
      {"group", "C0"},
      {"group", nullptr},
      {"element", "1"},
      {"element", 1.5},
      {"element", -1},
      {"element", 4},
      {"element", 1000000000000},
      {"element", true},
      {"canvas", 3},
      {"canvas", "round"},
      {"fill", "0"},
      {"fill", nullptr},
      {"input_size", json::array({13})},
      {"input_size", json::array({13, 8, 1})},
      {"input_size", json::array({0, 8})},
      {"input_size", json::array({13, -8})},
      {"input_size", json::array({13.5, 8})},
      {"input_size", "13x8"},
      {"input_size", json::array({13, 1 << 30})},
      {"canonical_size", json::array({13})},
      {"canonical_size", json::object()},
      {"exact", "true"},
      {"exact", 1},
      {"to_canonical", json::array({json::array({1, 0, 0})})},
      {"to_canonical", json::array({json::array({1, 0, 0}), json::array({0, 1})})},
      {"to_canonical", json::array({json::array({1, 0, "0"}), json::array({0, 1, 0})})},
      {"to_canonical", json::array({json::array({1, 0, nullptr}), json::array({0, 1, 0})})},
      {"to_canonical", "identity"},
      {"from_canonical", json::array({1, 0, 0, 0, 1, 0})},
      {"interpolation", "cubic"},
      {"interpolation", 1},
      {"disk_mask", "no"},
      {"scores", "high"},
      {"scores", json::array({0.1, "x"})},
  };
  for (const auto& [key, value] : bad) {
    json j = good;
    j[key] = value;
    expect_rejected(j, key);
  }
}

TEST(Record, RejectsFromCanonicalThatIsNotTheInverse) {
  json j = to_json(make_record(test::make_spec("C4"), {5, 5}, 1));
  j["from_canonical"] = j["to_canonical"];  // a quarter turn is not its own inverse
  expect_rejected(j, "from_canonical");
  j = to_json(make_record(test::make_spec("C4"), {5, 5}, 1));
  j["from_canonical"][0][2] = j["from_canonical"][0][2].get<double>() + 0.01;
  expect_rejected(j, "from_canonical");
  // Rounding noise in a written matrix is fine.
  j = to_json(make_record(test::make_spec("C8"), {5, 5}, 1));
  j["from_canonical"][1][1] = j["from_canonical"][1][1].get<double>() + 1e-12;
  EXPECT_NO_THROW(record_from_json(j));
}

TEST(Record, ElementOutOfRangeIsRejected) {
  for (const char* group : {"C1", "C4", "D4", "C8"}) {
    const Group g = Group::parse(group);
    json j = to_json(make_record(test::make_spec(group), {4, 4}, 0));
    j["element"] = g.order();
    expect_rejected(j, "element");
    j["element"] = -1;
    expect_rejected(j, "element");
    j = to_json(make_record(test::make_spec(group), {4, 4}, g.order() - 1));
    EXPECT_NO_THROW(record_from_json(j));
  }
}

// Records compose like the group: acting with g, then with h on the result, is the record of
// h * g. For square inputs on every policy but diagonal (whose canvas grows), and for
// non-square inputs on the square canvas (g . I is the square element image).
TEST(Record, RecordsComposeAsMatrixProducts) {
  struct Case {
    const char* group;
    CanvasPolicy canvas;
    cv::Size size;
  };
  const Case cases[] = {
      {"C4", CanvasPolicy::square, {7, 7}},  {"D4", CanvasPolicy::square, {8, 8}},
      {"D4", CanvasPolicy::keep, {5, 5}},    {"C8", CanvasPolicy::square, {9, 9}},
      {"D12", CanvasPolicy::keep, {10, 10}}, {"D4", CanvasPolicy::square, {9, 4}},
      {"C4", CanvasPolicy::square, {3, 8}},  {"D2", CanvasPolicy::square, {320, 160}}};
  for (const Case& c : cases) {
    const OrbitSpec spec = test::make_spec(c.group, c.canvas);
    const Group& g = spec.group;
    for (int a = 0; a < g.order(); ++a) {
      const TransformRecord first = make_record(spec, c.size, a);
      for (int b = 0; b < g.order(); ++b) {
        const TransformRecord second = make_record(spec, first.canonical_size, b);
        const TransformRecord both = make_record(spec, c.size, g.compose(b, a));
        const Affine2 product = second.to_canonical * first.to_canonical;
        EXPECT_LE(product.distance(both.to_canonical), 1e-12) << c.group << " " << b << "*" << a;
        EXPECT_LE((first.from_canonical * second.from_canonical).distance(both.from_canonical),
                  1e-12);
      }
    }
  }
}

struct TempDir {
  std::filesystem::path path;
  TempDir() {
    path =
        std::filesystem::temp_directory_path() / ("eq-record-test-" + std::to_string(::getpid()));
    std::filesystem::create_directories(path);
  }
  ~TempDir() { std::filesystem::remove_all(path); }
};

TEST(Record, ReadsRecordFiles) {
  TempDir dir;
  const TransformRecord r = sample_records()[2];
  const std::string good = (dir.path / "good.json").string();
  std::ofstream(good) << to_json(r).dump(2) << "\n";
  expect_same_record(read_record_file(good), r);

  const std::string broken = (dir.path / "broken.json").string();
  std::ofstream(broken) << "{\"group\": \"C4\",";
  try {
    read_record_file(broken);
    ADD_FAILURE() << "read broken JSON";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("broken.json"), std::string::npos) << e.what();
  }
  const std::string bad_group = (dir.path / "bad_group.json").string();
  json j = to_json(r);
  j["group"] = "Q7";
  std::ofstream(bad_group) << j.dump();
  try {
    read_record_file(bad_group);
    ADD_FAILURE() << "read a bad group";
  } catch (const UsageError& e) {
    ADD_FAILURE() << "a bad record file is a data error, not a usage error: " << e.what();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad_group.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("Q7"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_record_file((dir.path / "missing.json").string()), Error);
}

TEST(Record, CheckFits) {
  const TransformRecord r = make_record(test::make_spec("C4"), {6, 4}, 1);
  EXPECT_NO_THROW(check_fits(r, {6, 4}, "the image"));
  try {
    check_fits(r, {4, 6}, "the image");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("6x4"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("4x6"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace eq
