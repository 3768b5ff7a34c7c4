// World-frame field types, calibrations and maps against independent oracles: world points
// derived by hand from Ravens' pix_to_xyz, closed-form quarter turns, Eigen's rotations, the
// content a pixel shows in a real photograph before and after the turn.
#include <gtest/gtest.h>

#include <unistd.h>
#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>

#include "eq/action/calibration.hpp"
#include "eq/action/rotation.hpp"
#include "eq/action/schema.hpp"
#include "eq/error.hpp"
#include "eq/io/frame_reader.hpp"
#include "eq/io/frame_writer.hpp"
#include "eq/orbit.hpp"
#include "eq/record.hpp"
#include "test_support.hpp"

namespace eq::action {
namespace {

constexpr double kRavensPixel = 0.003125;

const char* const kRavensCalibration =
    R"({"bounds": [[0.25, 0.75], [-0.5, 0.5], [0.0, 0.28]], "pixel_size": 0.003125})";

Schema schema_of(const std::string& fields, const std::string& calibration = kRavensCalibration) {
  return Schema::from_json(parse_document(
      R"({"calibration": )" + calibration + R"(, "fields": )" + fields + "}", "the test schema"));
}

TransformRecord record_of(const char* group, cv::Size input, int element) {
  OrbitSpec spec;
  spec.group = Group::parse(group);
  return make_record(spec, input, element);
}

double number(const Json& v) {
  return v.get<double>();
}

TEST(ActionWorld, RavensOnScreenCounterClockwiseIsWorldClockwise) {
  // The 160 x 320 Ravens heightmap, element r^1 (a CCW quarter turn as displayed) taking the
  // observation into the canonical frame.
  const TransformRecord record = record_of("C4", cv::Size(160, 320), 1);
  Calibration calibration = Calibration::from_json(parse_document(kRavensCalibration, "c"), "c");
  const FrameMap map = frame_map_for(record, /*inverse=*/true, &calibration);
  ASSERT_TRUE(map.world);
  // World x -> -y and y -> x: the linear part of Rz(-90 deg), a clockwise turn seen from above.
  const Eigen::Matrix2d l = map.world->planar.linear();
  EXPECT_NEAR(l(0, 0), 0, 1e-12);
  EXPECT_NEAR(l(0, 1), 1, 1e-12);
  EXPECT_NEAR(l(1, 0), -1, 1e-12);
  EXPECT_NEAR(l(1, 1), 0, 1e-12);
  EXPECT_NEAR(map.world->angle(), -std::numbers::pi / 2, 1e-12);
  EXPECT_FALSE(map.world->mirrors());
  // The canvas calibration is derived: 320 x 320 at offset (80, 0), x from 0.25 - 80 s = 0.
  const Affine2 canvas = calibration.canonical_for(record);
  EXPECT_NEAR(canvas.apply({0, 0}).x(), 0.0, 1e-15);
  EXPECT_NEAR(canvas.apply({0, 0}).y(), -0.5, 1e-15);
}

TEST(ActionWorld, RavensPickLandsAtTheWorldPointItsPixelShows) {
  if (!test::have_skimage()) {
    GTEST_SKIP() << "python3-skimage's images are missing";
  }
  // A real photograph as a 160 x 320 (W x H) observation; its "height" channel in metres.
  const cv::Mat photo = test::photo_sized("astronaut.png", cv::Size(160, 320));
  cv::Mat gray;
  cv::extractChannel(photo, gray, 0);
  cv::Mat height;
  gray.convertTo(height, CV_32F, 0.28 / 255.0);
  const Schema schema = schema_of(R"([{"path": "/pose0/0", "type": "world_point",
                                       "z": "heightmap"}])");
  for (int element = 0; element < 4; ++element) {
    OrbitSpec spec;
    spec.group = Group::parse("C4");
    const Orbit orbit(photo, spec);
    const cv::Mat& canonical = orbit.element(element);
    const TransformRecord record = make_record(spec, photo.size(), element);
    FrameMap back = frame_map_for(record, false, schema.calibration());
    back.heightmap = &height;
    for (const cv::Point p :
         {cv::Point(0, 0), cv::Point(40, 100), cv::Point(159, 319), cv::Point(123, 7)}) {
      // Where the pixel went, by the conventions: canvas (x + 80, y) turned CCW k times about
      // (159.5, 159.5): (u, v) -> (v, -u) per quarter turn.
      double u = p.x + 80 - 159.5;
      double v = p.y - 159.5;
      for (int k = 0; k < element; ++k) {
        const double t = u;
        u = v;
        v = -t;
      }
      const cv::Point q(static_cast<int>(u + 159.5), static_cast<int>(v + 159.5));
      ASSERT_EQ(canonical.at<cv::Vec3b>(q), photo.at<cv::Vec3b>(p)) << "same content";
      // A policy on the canonical canvas picks q; Ravens' pix_to_xyz on the canvas, whose x
      // starts at 0.25 - 80 s = 0 and y at -0.5.
      const Json action = {
          {"pose0", Json::array({Json::array({kRavensPixel * q.x, -0.5 + kRavensPixel * q.y, 0.0}),
                                 Json::array({0, 0, 0, 1})})}};
      const Json got = schema.apply(action, back)["pose0"][0];
      EXPECT_NEAR(number(got[0]), 0.25 + kRavensPixel * p.x, 1e-12) << element;
      EXPECT_NEAR(number(got[1]), -0.5 + kRavensPixel * p.y, 1e-12) << element;
      EXPECT_NEAR(number(got[2]), height.at<float>(p), 1e-7) << element;
    }
  }
}

TEST(ActionWorld, CliportPresetByHand) {
  // Observation 160 x 320; C4 r^1: observation pixel (x, y) -> canonical (y, 239 - x).
  // Observation pixel (col 40, row 100) -> canonical (100, 199). The canonical policy's world
  // point (canvas x from 0, y from -0.5): (100 s, -0.5 + 199 s) = (0.3125, 0.121875). Mapped
  // back: (0.25 + 40 s, -0.5 + 100 s) = (0.375, -0.1875), z kept; the quaternions (relative
  // yaw, identity pick) are kept; pick [row 199, col 100] -> [row 100, col 40].
  const TransformRecord record = record_of("C4", cv::Size(160, 320), 1);
  const Schema schema =
      Schema::from_json(parse_document(R"({"calibration": )" + std::string(kRavensCalibration) +
                                           R"(, "fields": [
      {"path": "/pose0/0", "type": "world_point"},
      {"path": "/pose0/1", "type": "quaternion", "motion": "invariant"},
      {"path": "/pick", "type": "pixel_point", "order": "yx", "slice": [0, 2]},
      {"path": "/pick", "type": "invariant", "slice": [2, 3]}]})",
                                       "s"));
  const Json action = parse_document(
      R"({"pose0": [[0.3125, 0.121875, 0.05], [0, 0, 0.25881904510252074, 0.9659258262890683]],
          "pick": [199, 100, 0.5]})",
      "a");
  const Json got = schema.apply(action, frame_map_for(record, false, schema.calibration()));
  EXPECT_NEAR(number(got["pose0"][0][0]), 0.375, 1e-12);
  EXPECT_NEAR(number(got["pose0"][0][1]), -0.1875, 1e-12);
  EXPECT_EQ(number(got["pose0"][0][2]), 0.05);
  EXPECT_EQ(got["pose0"][1], action["pose0"][1]);
  EXPECT_EQ(number(got["pick"][0]), 100);
  EXPECT_EQ(number(got["pick"][1]), 40);
  EXPECT_EQ(number(got["pick"][2]), 0.5);
}

// ---- random actions of every type ---------------------------------------------------------

const char* const kAllTypes = R"([
  {"path": "/p", "type": "world_point"},
  {"path": "/p2", "type": "world_point", "dims": 2},
  {"path": "/v", "type": "world_vector"},
  {"path": "/yaw", "type": "yaw"},
  {"path": "/yawd", "type": "yaw", "units": "deg"},
  {"path": "/q", "type": "quaternion"},
  {"path": "/qw", "type": "quaternion", "order": "wxyz", "motion": "base_delta"},
  {"path": "/aa", "type": "axis_angle"},
  {"path": "/aad", "type": "axis_angle", "motion": "base_delta"},
  {"path": "/e", "type": "euler", "axes": "xyz"},
  {"path": "/E", "type": "euler", "axes": "ZYZ", "units": "deg", "motion": "base_delta"},
  {"path": "/m", "type": "rotation_matrix"},
  {"path": "/mf", "type": "rotation_matrix", "motion": "base_delta"},
  {"path": "/pose", "type": "pose"},
  {"path": "/posee", "type": "pose", "rotation": "euler", "axes": "XYZ", "motion": "base_delta"},
  {"path": "/tool", "type": "quaternion", "motion": "tool_delta"}])";

Json numbers(const std::vector<double>& v) {
  Json out = Json::array();
  for (double x : v) {
    out.push_back(x);
  }
  return out;
}

Json random_action(std::mt19937& rng, bool orientations) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<double> a(-std::numbers::pi, std::numbers::pi);
  const Eigen::Quaterniond q = Eigen::Quaterniond::UnitRandom();
  const Eigen::Matrix3d r = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
  const Eigen::Vector3d e = matrix_to_euler(r, EulerAxes::parse("xyz", "w"));
  const Eigen::Vector3d big = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized() * 3.0;
  Json action = {{"p", numbers({0.5 + 0.2 * u(rng), 0.3 * u(rng), 0.1})},
                 {"p2", numbers({0.5 * u(rng), 0.5 * u(rng)})},
                 {"v", numbers({u(rng), u(rng), u(rng)})},
                 {"yaw", a(rng)},
                 {"yawd", a(rng) * 180 / std::numbers::pi},
                 {"keep", "untouched"}};
  if (orientations) {
    action["q"] = numbers({q.x(), q.y(), q.z(), q.w()});
    action["qw"] = numbers({q.w(), q.x(), q.y(), q.z()});
    action["aa"] = numbers({big.x(), big.y(), big.z()});
    action["aad"] = numbers({u(rng), u(rng), u(rng)});
    action["e"] = numbers({e.x(), e.y(), e.z()});
    const Eigen::Vector3d zyz =
        matrix_to_euler(r, EulerAxes::parse("ZYZ", "w")) * 180 / std::numbers::pi;
    action["E"] = numbers({zyz.x(), zyz.y(), zyz.z()});
    action["m"] =
        Json::array({numbers({r(0, 0), r(0, 1), r(0, 2)}), numbers({r(1, 0), r(1, 1), r(1, 2)}),
                     numbers({r(2, 0), r(2, 1), r(2, 2)})});
    action["mf"] =
        numbers({r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2)});
    action["pose"] = numbers({u(rng), u(rng), u(rng), q.x(), q.y(), q.z(), q.w()});
    action["posee"] =
        Json::array({numbers({u(rng), u(rng), u(rng)}), numbers({e.x(), e.y(), e.z()})});
    action["tool"] = numbers({q.x(), q.y(), q.z(), q.w()});
  }
  return action;
}

void expect_close(const Json& a, const Json& b, double tolerance, const std::string& where) {
  if (a.is_number() && b.is_number()) {
    EXPECT_NEAR(a.get<double>(), b.get<double>(), tolerance) << where;
  } else if (a.is_array() && b.is_array() && a.size() == b.size()) {
    for (std::size_t i = 0; i < a.size(); ++i) {
      expect_close(a[i], b[i], tolerance, where + "/" + std::to_string(i));
    }
  } else if (a.is_object() && b.is_object()) {
    for (const auto& [k, v] : a.items()) {
      ASSERT_TRUE(b.contains(k)) << where << "/" << k;
      expect_close(v, b[k], tolerance, where + "/" + k);
    }
  } else {
    EXPECT_EQ(a, b) << where;
  }
}

Schema all_types(bool orientations) {
  if (orientations) {
    return schema_of(kAllTypes);
  }
  return schema_of(R"([{"path": "/p", "type": "world_point"},
    {"path": "/p2", "type": "world_point", "dims": 2}, {"path": "/v", "type": "world_vector"},
    {"path": "/yaw", "type": "yaw"}, {"path": "/yawd", "type": "yaw", "units": "deg"}])");
}

TEST(ActionWorld, MapThenInverseIsTheIdentityForC4C8D4) {
  std::mt19937 rng(2026);
  for (const char* group : {"C4", "C8", "D4"}) {
    const Group g = Group::parse(group);
    for (int element = 0; element < g.order(); ++element) {
      const TransformRecord record = record_of(group, cv::Size(160, 320), element);
      const bool mirror = element >= g.rotations() && g.dihedral();
      const Schema schema = all_types(!mirror);
      for (int trial = 0; trial < 20; ++trial) {
        const Json a = random_action(rng, !mirror);
        const Json there = schema.apply(a, frame_map_for(record, true, schema.calibration()));
        const Json back = schema.apply(there, frame_map_for(record, false, schema.calibration()));
        expect_close(back, a, 1e-9, std::string(group) + " " + std::to_string(element));
      }
    }
  }
}

TEST(ActionWorld, MirrorsAreRefusedForOrientationsOnly) {
  const TransformRecord record = record_of("D4", cv::Size(160, 320), 4);
  const Schema q = schema_of(R"([{"path": "/q", "type": "quaternion"}])");
  const std::string message = test::error_of([&] {
    q.apply(Json{{"q", numbers({0, 0, 0, 1})}}, frame_map_for(record, false, q.calibration()));
  });
  EXPECT_NE(message.find("/q: the transform mirrors the world"), std::string::npos) << message;
  EXPECT_NE(message.find("handed gripper"), std::string::npos) << message;
  // Even an invariant (relative) orientation changes its sense under a mirror.
  const Schema inv = schema_of(R"([{"path": "/q", "type": "quaternion", "motion": "invariant"}])");
  EXPECT_THROW(inv.apply(Json{{"q", numbers({0, 0, 0, 1})}},
                         frame_map_for(record, false, inv.calibration())),
               Error);
  // A world point has a mirror image: the mirror f of x about the canvas centre, x = 0.5 -
  // (x - 0.5) in the Ravens calibration of the 320 x 320 canvas... mapped and back, exactly.
  const Schema p = schema_of(R"([{"path": "/p", "type": "world_point"}])");
  const Json got =
      p.apply(Json{{"p", numbers({0.3, 0.1, 0.2})}}, frame_map_for(record, false, p.calibration()));
  // Canvas centre pixel 159.5 is world x = 0 + 159.5 s = 0.4984375 on the canvas and
  // 0.25 + 79.5 s = 0.4984375 in the observation: x -> 2 * 0.4984375 - x.
  EXPECT_NEAR(number(got["p"][0]), 2 * 0.4984375 - 0.3, 1e-12);
  EXPECT_NEAR(number(got["p"][1]), 0.1, 1e-12);
}

// Rz of a world turn by phi, from the textbook.
Eigen::Matrix3d rz(double phi) {
  Eigen::Matrix3d r;
  r << std::cos(phi), -std::sin(phi), 0, std::sin(phi), std::cos(phi), 0, 0, 0, 1;
  return r;
}

TEST(ActionWorld, RepresentationsCommuteWithConversion) {
  // Observation on a square canvas so that the world map is a pure rotation about its centre;
  // C8 element 3 (to_canonical, CCW 135 degrees as displayed) is world -135 degrees in the
  // Ravens layout; from_canonical is world +135.
  const TransformRecord record = record_of("C8", cv::Size(320, 320), 3);
  const Schema schema = schema_of(kAllTypes);
  const FrameMap map = frame_map_for(record, false, schema.calibration());
  const Eigen::Matrix3d turn = rz(3 * std::numbers::pi / 4);
  std::mt19937 rng(5);
  for (int trial = 0; trial < 30; ++trial) {
    const Json a = random_action(rng, true);
    const Json got = schema.apply(a, map);
    // Every representation of the absolute orientation, converted back independently, is
    // Rz R of the input.
    auto q_of = [](const Json& v, bool wxyz) {
      return wxyz ? Eigen::Quaterniond(number(v[0]), number(v[1]), number(v[2]), number(v[3]))
                  : Eigen::Quaterniond(number(v[3]), number(v[0]), number(v[1]), number(v[2]));
    };
    const Eigen::Matrix3d r_q = q_of(a["q"], false).toRotationMatrix();
    EXPECT_LT((q_of(got["q"], false).toRotationMatrix() - turn * r_q).cwiseAbs().maxCoeff(), 1e-12);
    const Eigen::Vector3d w(number(got["aa"][0]), number(got["aa"][1]), number(got["aa"][2]));
    const Eigen::Vector3d w0(number(a["aa"][0]), number(a["aa"][1]), number(a["aa"][2]));
    EXPECT_LT((Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix() -
               turn * Eigen::AngleAxisd(w0.norm(), w0.normalized()).toRotationMatrix())
                  .cwiseAbs()
                  .maxCoeff(),
              1e-12);
    Eigen::Matrix3d m_in, m_out;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        m_in(i, j) = number(a["m"][i][j]);
        m_out(i, j) = number(got["m"][i][j]);
      }
    }
    EXPECT_LT((m_out - turn * m_in).cwiseAbs().maxCoeff(), 1e-12);
    // Extrinsic xyz: R = Rz(c) Ry(b) Rx(a) by hand.
    auto xyz = [](const Json& e) {
      return Eigen::Matrix3d(Eigen::AngleAxisd(number(e[2]), Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(number(e[1]), Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(number(e[0]), Eigen::Vector3d::UnitX()));
    };
    EXPECT_LT((xyz(got["e"]) - turn * xyz(a["e"])).cwiseAbs().maxCoeff(), 1e-12);
    // The four inputs are one rotation m_in; so are the four outputs.
    EXPECT_LT((xyz(got["e"]) - m_out).cwiseAbs().maxCoeff(), 1e-12);
    // Base-frame deltas conjugate: the wxyz quaternion and the flat matrix.
    const Eigen::Matrix3d d = q_of(a["qw"], true).toRotationMatrix();
    EXPECT_LT((q_of(got["qw"], true).toRotationMatrix() - turn * d * turn.transpose())
                  .cwiseAbs()
                  .maxCoeff(),
              1e-12);
    const Eigen::Vector3d dw(number(a["aad"][0]), number(a["aad"][1]), number(a["aad"][2]));
    const Eigen::Vector3d dw_got(number(got["aad"][0]), number(got["aad"][1]),
                                 number(got["aad"][2]));
    EXPECT_LT((dw_got - turn * dw).norm(), 1e-12);
    // Tool-frame deltas are invariant; yaw adds the turn.
    EXPECT_EQ(got["tool"], a["tool"]);
    EXPECT_NEAR(std::remainder(number(got["yaw"]) - number(a["yaw"]) - 3 * std::numbers::pi / 4,
                               2 * std::numbers::pi),
                0, 1e-12);
  }
}

TEST(ActionWorld, MappingTwiceIsMappingByTheProduct) {
  // Two world maps by hand: a turn by 0.4 about (0.1, 0.2) and one by -1.1 about (0.5, -0.3).
  auto about = [](double phi, double cx, double cy) {
    Eigen::Matrix2d l;
    l << std::cos(phi), -std::sin(phi), std::sin(phi), std::cos(phi);
    return Affine2::about(l, Eigen::Vector2d(cx, cy));
  };
  FrameMap first(Affine2{}), second(Affine2{}), product(Affine2{});
  first.world = WorldMap{about(0.4, 0.1, 0.2), Affine2{}, 0.0, "", false};
  second.world = WorldMap{about(-1.1, 0.5, -0.3), Affine2{}, 0.0, "", false};
  product.world = WorldMap{second.world->planar * first.world->planar, Affine2{}, 0.0, "", false};
  const Schema schema = schema_of(kAllTypes);
  std::mt19937 rng(9);
  for (int trial = 0; trial < 30; ++trial) {
    const Json a = random_action(rng, true);
    const Json twice = schema.apply(schema.apply(a, first), second);
    const Json once = schema.apply(a, product);
    // Euler angles and axis-angle vectors may pick another branch: compare what they mean.
    for (const char* key : {"p", "p2", "v", "q", "qw", "aad", "m", "mf", "pose", "tool"}) {
      expect_close(twice[key], once[key], 1e-9, key);
    }
    for (const char* key : {"yaw", "yawd"}) {
      const double turn = std::string(key) == "yaw" ? 2 * std::numbers::pi : 360.0;
      EXPECT_NEAR(std::remainder(number(twice[key]) - number(once[key]), turn), 0, 1e-9);
    }
    const EulerAxes xyz = EulerAxes::parse("xyz", "w");
    auto e = [&](const Json& v) {
      return euler_to_matrix(Eigen::Vector3d(number(v[0]), number(v[1]), number(v[2])), xyz);
    };
    EXPECT_LT((e(twice["e"]) - e(once["e"])).cwiseAbs().maxCoeff(), 1e-9);
  }
}

// ---- maps -------------------------------------------------------------------------------------

TEST(ActionWorld, NestedMapsTurnLikeTheImageAndKeepTheirChannels) {
  // A 5 x 3 (W x H) observation on a 5 x 5 canvas at offset (0, 1); r^1 takes input (x, y) to
  // canonical (y + 1, 4 - x). A 5 x 5 canonical map of 3 channels, value 100 r + 10 c + k,
  // mapped back: input pixel (x, y) holds the canonical value at (y + 1, 4 - x).
  const TransformRecord record = record_of("C4", cv::Size(5, 3), 1);
  Json map = Json::array();
  for (int r = 0; r < 5; ++r) {
    Json row = Json::array();
    for (int c = 0; c < 5; ++c) {
      row.push_back(Json::array({100 * r + 10 * c, 100 * r + 10 * c + 1, 100 * r + 10 * c + 2}));
    }
    map.push_back(row);
  }
  const Schema schema = Schema::from_shorthands({"/m=map,interpolation=nearest"});
  const Json got = schema.apply(Json{{"m", map}}, frame_map_for(record, false, nullptr))["m"];
  ASSERT_EQ(got.size(), 3u);     // rows
  ASSERT_EQ(got[0].size(), 5u);  // columns
  for (int y = 0; y < 3; ++y) {
    for (int x = 0; x < 5; ++x) {
      const int cx = y + 1;
      const int cy = 4 - x;
      for (int k = 0; k < 3; ++k) {
        EXPECT_EQ(number(got[y][x][k]), 100 * cy + 10 * cx + k) << x << "," << y << "," << k;
      }
    }
  }
  // A map of the wrong size is refused, naming both sizes.
  const std::string message = test::error_of([&] {
    schema.apply(Json{{"m", Json::array({Json::array({1, 2})})}},
                 frame_map_for(record, false, nullptr));
  });
  EXPECT_NE(message.find("2x1 map, but the frame it is in is 5x5"), std::string::npos) << message;
}

TEST(ActionWorld, MapFilesOfACanonicalPhotoComeBackAsThePhoto) {
  if (!test::have_skimage()) {
    GTEST_SKIP() << "python3-skimage's images are missing";
  }
  namespace fs = std::filesystem;
  const fs::path folder = fs::temp_directory_path() / ("eq_map_test_" + std::to_string(getpid()));
  fs::create_directories(folder / "out");
  const cv::Mat photo = test::photo_sized("chelsea.png", cv::Size(225, 224));
  const Schema schema = Schema::from_shorthands({"/heat=map"});
  for (const char* group : {"C4", "D4"}) {
    const Group g = Group::parse(group);
    for (int element = 0; element < g.order(); ++element) {
      OrbitSpec spec;
      spec.group = g;
      const cv::Mat canonical = Orbit(photo, spec).element(element);
      const std::string path = (folder / "heat.png").string();
      io::write_image_file(path, canonical);
      FrameMap map = frame_map_for(make_record(spec, photo.size(), element), false, nullptr);
      map.map_folder = (folder / "out").string();
      const Json got = schema.apply(Json{{"heat", path}}, map);
      EXPECT_EQ(got["heat"], (folder / "out" / "heat.png").string());
      const cv::Mat back = io::read_image_file(got["heat"].get<std::string>()).image;
      EXPECT_TRUE(test::same_bytes(back, photo)) << group << " " << element;
    }
  }
  fs::remove_all(folder);
}

// ---- normalisation ----------------------------------------------------------------------------

TEST(ActionWorld, NormalisedChunksByOpenVlaOftFormulas) {
  // OFT: a = (n + 1) / 2 (hi - lo + 1e-8) + lo; n = 2 (a - lo) / (hi - lo + 1e-8) - 1.
  const std::vector<double> lo = {-0.8, -0.6, -0.9, -0.1, -0.2, -0.3, -1};
  const std::vector<double> hi = {0.9, 0.7, 0.95, 0.12, 0.2, 0.33, 1};
  Json norm = Json::array();
  norm.push_back(Json{{"path", "/actions/*"},
                      {"low", numbers(lo)},
                      {"high", numbers(hi)},
                      {"mask", Json::array({true, true, true, true, true, true, false})},
                      {"epsilon", 1e-8}});
  Json doc = parse_document(R"({"calibration": {"pixel_to_world": [[1, 0, 0], [0, -1, 0]]},
    "fields": [
      {"path": "/actions/*", "type": "world_vector", "slice": [0, 3]},
      {"path": "/actions/*", "type": "axis_angle", "motion": "base_delta", "slice": [3, 6]},
      {"path": "/actions/*", "type": "invariant", "slice": [6, 7]}]})",
                            "s");
  doc["normalization"] = norm;
  const Schema schema = Schema::from_json(doc);
  // C4 r^3 to_canonical; from_canonical turns CCW by 90 degrees on screen, which is world +90
  // in a north-up view ([[1, 0], [0, -1]]): (x, y) -> (-y, x).
  const TransformRecord record = record_of("C4", cv::Size(224, 224), 3);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  Json chunk = Json::array();
  for (int step = 0; step < 8; ++step) {
    chunk.push_back(
        numbers({u(rng), u(rng), u(rng), u(rng), u(rng), u(rng), step % 2 ? 1.0 : -1.0}));
  }
  ApplyReport report;
  const Json got =
      schema.apply(Json{{"actions", chunk}}, frame_map_for(record, false, schema.calibration()),
                   report)["actions"];
  auto un = [&](double n, int i) { return (n + 1) / 2 * (hi[i] - lo[i] + 1e-8) + lo[i]; };
  auto re = [&](double a, int i) { return 2 * (a - lo[i]) / (hi[i] - lo[i] + 1e-8) - 1; };
  std::size_t expected_out = 0;
  for (int step = 0; step < 8; ++step) {
    std::vector<double> a(7);
    for (int i = 0; i < 6; ++i) {
      a[i] = un(number(chunk[step][i]), i);
    }
    const std::vector<double> turned = {-a[1], a[0], a[2], -a[4], a[3], a[5]};
    for (int i = 0; i < 6; ++i) {
      const double n = re(turned[i], i);
      EXPECT_NEAR(number(got[step][i]), n, 1e-12) << step << " " << i;
      expected_out += std::abs(n) > 1 ? 1 : 0;
    }
    EXPECT_EQ(got[step][6], chunk[step][6]);
  }
  EXPECT_EQ(report.out_of_bounds.size(), expected_out);
}

TEST(ActionWorld, OutOfBoundsIsReportedNotClipped) {
  const Schema schema = Schema::from_json(parse_document(R"({
    "calibration": {"pixel_to_world": [[1, 0, 0], [0, -1, 0]]},
    "normalization": [{"path": "/a", "low": [-1, -0.5, 0], "high": [1, 0.5, 1]}],
    "fields": [{"path": "/a", "type": "world_vector"}]})",
                                                         "s"));
  // World +90: (x, y) -> (-y, x). x = 1 (n = 1) lands on y, whose bounds are [-0.5, 0.5]:
  // n = 2 (1 + 0.5) / 1 - 1 = 2.
  const TransformRecord record = record_of("C4", cv::Size(4, 4), 3);
  ApplyReport report;
  const Json got = schema.apply(Json{{"a", numbers({1, 0, 0.5})}},
                                frame_map_for(record, false, schema.calibration()), report);
  // Un-normalised (1, 0, 0.75); turned (-0, 1, 0.75); re-normalised (0, 2, 0.5).
  EXPECT_NEAR(number(got["a"][0]), 0.0, 1e-12);
  EXPECT_NEAR(number(got["a"][1]), 2.0, 1e-12);
  ASSERT_EQ(report.out_of_bounds.size(), 1u);
  EXPECT_EQ(report.out_of_bounds[0].path, "/a/1");
  EXPECT_NEAR(report.out_of_bounds[0].value, 2.0, 1e-12);
}

}  // namespace
}  // namespace eq::action
