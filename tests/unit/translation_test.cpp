// The translation canonicalizer (translation.hpp) against oracles written from its contract
// alone: the centring point by a plain loop in double, the shift by rounding that point half away
// from zero, the centred canvas by a loop that moves pixels one by one, and the turns by the
// integer oracle of test_support. On photographs put on a background, at the odd sizes, for
// every exact group and canvas policy: canon(g . shift_d(I)) == canon(I) byte for byte, and the
// estimated maps compose, to_canonical(g . shift_d(I)) * g * shift_d == to_canonical(I).
#include "eq/translation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "eq/canon.hpp"
#include "eq/check/canon_audit.hpp"
#include "eq/error.hpp"
#include "eq/record.hpp"
#include "eq/score/moments.hpp"
#include "test_support.hpp"

namespace eq {
namespace {

const Translation kModes[] = {Translation::mass, Translation::foreground, Translation::peak};

// ---- oracles ----------------------------------------------------------------------------------

struct OraclePoint {
  bool found = false;
  double x = 0, y = 0;
};

// The point of the header by a plain loop over double samples (no quantisation).
OraclePoint oracle_point(const cv::Mat& image, Translation mode, double background) {
  cv::Mat samples;
  image.convertTo(samples, CV_64F);
  const int channels = image.channels();
  cv::Mat weights(image.size(), CV_64F, cv::Scalar(0));
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      double w = 0;
      for (int c = 0; c < channels; ++c)
        w += std::abs(samples.ptr<double>(y)[x * channels + c] - background);
      weights.at<double>(y, x) = w;
    }
  }
  double largest = 0;
  cv::minMaxLoc(weights, nullptr, &largest);
  double sum = 0, sx = 0, sy = 0;
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      const double w = weights.at<double>(y, x);
      double weight = 0;
      if (mode == Translation::mass)
        weight = w;
      else if (mode == Translation::foreground)
        weight = w > 0 ? 1 : 0;
      else
        weight = (w > 0 && w == largest) ? 1 : 0;
      sum += weight;
      sx += weight * x;
      sy += weight * y;
    }
  }
  if (sum == 0)
    return {};
  return {true, sx / sum, sy / sum};
}

// round(v), an exact half decided as the header says: t lands away from the first other point
// whose coordinate differs (u = that coordinate - t's), or away from zero.
int oracle_round(double v, const std::vector<double>& u) {
  const double f = std::floor(v);
  if (v - f != 0.5)
    return static_cast<int>(v - f < 0.5 ? f : f + 1);
  for (double du : u) {
    if (du > 0)
      return static_cast<int>(f);
    if (du < 0)
      return static_cast<int>(f + 1);
  }
  return static_cast<int>(v < 0 ? f : f + 1);
}

// The shift of the header for `mode`, from the oracle's points, on the oracle's canvas.
cv::Point oracle_shift(const cv::Mat& image, Translation mode, double background,
                       const test::OracleCanvas& canvas) {
  const OraclePoint t = oracle_point(image, mode, background);
  if (!t.found)
    return {0, 0};
  std::vector<double> ux, uy;
  for (Translation other : kModes) {
    if (other == mode)
      continue;
    const OraclePoint o = oracle_point(image, other, background);
    ux.push_back(o.x - t.x);
    uy.push_back(o.y - t.y);
  }
  return {oracle_round((canvas.size.width - 1) / 2.0 - (t.x + canvas.offset.x), ux),
          oracle_round((canvas.size.height - 1) / 2.0 - (t.y + canvas.offset.y), uy)};
}

// The input moved pixel by pixel onto its canvas at offset + shift; what falls outside is lost.
cv::Mat oracle_centred(const cv::Mat& image, const test::OracleCanvas& canvas, cv::Point shift,
                       double fill) {
  cv::Mat out(canvas.size, image.type(), cv::Scalar::all(fill));
  const std::size_t bytes = image.elemSize();
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      const int tx = x + canvas.offset.x + shift.x;
      const int ty = y + canvas.offset.y + shift.y;
      if (tx >= 0 && ty >= 0 && tx < out.cols && ty < out.rows)
        std::memcpy(out.ptr(ty) + tx * bytes, image.ptr(y) + x * bytes, bytes);
    }
  }
  return out;
}

// `content` at `at` in a frame of `size` filled with `fill`.
cv::Mat in_frame(const cv::Mat& content, cv::Size size, cv::Point at, double fill) {
  cv::Mat frame(size, content.type(), cv::Scalar::all(fill));
  content.copyTo(frame(cv::Rect(at, content.size())));
  return frame;
}

OrbitSpec spec_with(const std::string& group, Translation mode,
                    CanvasPolicy canvas = CanvasPolicy::square, double fill = 0.0) {
  OrbitSpec spec = test::make_spec(group, canvas, fill);
  spec.translation = mode;
  return spec;
}

// The first photographs (colour and grey), cut to a size, in three depths.
struct Scene {
  std::string name;
  cv::Mat content;
};

std::vector<Scene> scenes(cv::Size size, std::size_t photos = 4) {
  std::vector<Scene> out;
  std::vector<std::string> names = test::photo_names();
  names.resize(std::min(names.size(), photos));
  for (const std::string& photo : names) {
    const cv::Mat u8 = test::photo_sized(photo, size);
    out.push_back({photo + " u8", u8});
    out.push_back({photo + " u16", test::to_u16(u8)});
    out.push_back({photo + " f32", test::to_f32(u8)});
  }
  return out;
}

std::string size_name(cv::Size s) {
  return std::to_string(s.width) + "x" + std::to_string(s.height);
}

// ---- tests ------------------------------------------------------------------------------------

TEST(Translation, ParsesModes) {
  for (const std::string& name : translation_names())
    EXPECT_EQ(to_string(parse_translation(name)), name);
  EXPECT_EQ(parse_translation("none"), Translation::none);
  const std::string message = test::error_of([] { parse_translation("centroid"); });
  EXPECT_NE(message.find("'centroid'"), std::string::npos) << message;
  EXPECT_THROW(parse_translation("Mass"), UsageError);
}

TEST(Translation, ShiftsWorkedByHand) {
  // One lit pixel of a 4 x 4 image: the centre is (1.5, 1.5), and halves round away from zero.
  const auto shift_of = [](cv::Point lit, cv::Size size) {
    cv::Mat image(size, CV_8UC1, cv::Scalar(0));
    image.at<unsigned char>(lit) = 200;
    return centring_shift(image, make_canvas(size, CanvasPolicy::keep), Translation::mass, 0.0);
  };
  EXPECT_EQ(shift_of({0, 0}, {4, 4}), cv::Point(2, 2));
  EXPECT_EQ(shift_of({3, 3}, {4, 4}), cv::Point(-2, -2));
  EXPECT_EQ(shift_of({0, 3}, {4, 4}), cv::Point(2, -2));
  EXPECT_EQ(shift_of({1, 2}, {4, 4}), cv::Point(1, -1));
  EXPECT_EQ(shift_of({2, 2}, {5, 5}), cv::Point(0, 0));
  EXPECT_EQ(shift_of({0, 4}, {5, 5}), cv::Point(2, -2));
  EXPECT_EQ(shift_of({0, 0}, {1, 1}), cv::Point(0, 0));
  // Two pixels of weights 1 and 3 on a 1 x 7 row: the mass is at t = 4.5, c = 3, c - t = -1.5,
  // a half: the foreground point (4) is before t, so t lands after the centre: -1, not -2.
  cv::Mat row(1, 7, CV_8UC1, cv::Scalar(0));
  row.at<unsigned char>(0, 3) = 1;
  row.at<unsigned char>(0, 5) = 3;
  const Canvas keep = make_canvas(row.size(), CanvasPolicy::keep);
  EXPECT_EQ(centring_shift(row, keep, Translation::mass, 0.0), cv::Point(-1, 0));
  // Mirrored, the tie goes the mirrored way: t = 1.5 -> c - t = 1.5, foreground at 2 -> +1.
  cv::Mat mirrored;
  cv::flip(row, mirrored, 1);
  EXPECT_EQ(centring_shift(mirrored, keep, Translation::mass, 0.0), cv::Point(1, 0));
  // Moved by one pixel the shift moves by one: t = 3.5, c - t = -0.5, -> 0 (not -1).
  cv::Mat moved(1, 7, CV_8UC1, cv::Scalar(0));
  moved.at<unsigned char>(0, 2) = 1;
  moved.at<unsigned char>(0, 4) = 3;
  EXPECT_EQ(centring_shift(moved, keep, Translation::mass, 0.0), cv::Point(0, 0));
  // foreground: t = 4 -> -1; peak: t = 5 -> -2.
  EXPECT_EQ(centring_shift(row, keep, Translation::foreground, 0.0), cv::Point(-1, 0));
  EXPECT_EQ(centring_shift(row, keep, Translation::peak, 0.0), cv::Point(-2, 0));
  // The background counts from the fill value: on a white background the dark pixel weighs.
  cv::Mat white(1, 7, CV_8UC1, cv::Scalar(255));
  white.at<unsigned char>(0, 6) = 0;
  EXPECT_EQ(centring_shift(white, keep, Translation::mass, 255.0), cv::Point(-3, 0));
  // An empty image and Translation::none do not move.
  EXPECT_EQ(centring_shift(cv::Mat(3, 5, CV_8UC3, cv::Scalar::all(0)),
                           make_canvas({5, 3}, CanvasPolicy::square), Translation::mass, 0.0),
            cv::Point(0, 0));
  EXPECT_EQ(centring_shift(row, keep, Translation::none, 0.0), cv::Point(0, 0));
  // A NaN or infinite sample weighs nothing.
  cv::Mat depth(1, 7, CV_32FC1, cv::Scalar(0));
  depth.at<float>(0, 0) = std::numeric_limits<float>::quiet_NaN();
  depth.at<float>(0, 1) = std::numeric_limits<float>::infinity();
  depth.at<float>(0, 6) = 0.25f;
  EXPECT_EQ(centring_shift(depth, keep, Translation::mass, 0.0), cv::Point(-3, 0));
}

TEST(Translation, PointsMatchThePlainLoop) {
  if (!test::have_skimage())
    GTEST_SKIP() << "python3-skimage's images are missing";
  std::vector<cv::Mat> images;
  for (cv::Size size : test::odd_sizes()) {
    for (const Scene& s : scenes(size))
      images.push_back(s.content);
  }
  images.push_back(test::with_height(test::photo_sized("astronaut.png", {33, 21}),
                                     test::photo_sized("camera.png", {33, 21})));
  images.push_back(test::random_image({17, 9}, CV_32FC2, 3));
  for (const cv::Mat& image : images) {
    for (Translation mode : kModes) {
      for (double background : {0.0, 0.5, 37.0}) {
        SCOPED_TRACE(size_name(image.size()) + " type " + std::to_string(image.type()) + " " +
                     to_string(mode) + " background " + std::to_string(background));
        const OraclePoint expected = oracle_point(image, mode, background);
        const auto found = centring_point(image, mode, background);
        ASSERT_EQ(found.has_value(), expected.found);
        if (!expected.found)
          continue;
        // Integer weights are exact; float weights are quantised to 2^-20 of the largest.
        const bool exact = image.depth() != CV_32F && background == std::floor(background);
        if (mode == Translation::peak && !exact)
          continue;  // ties among float weights are decided after quantisation
        const double tolerance = exact ? 1e-9 : 1e-4;
        EXPECT_NEAR(found->x, expected.x, tolerance);
        EXPECT_NEAR(found->y, expected.y, tolerance);
      }
    }
  }
}

TEST(Translation, OrbitCentresTheInputOnEveryCanvas) {
  if (!test::have_skimage())
    GTEST_SKIP() << "python3-skimage's images are missing";
  for (cv::Size size : test::odd_sizes()) {
    for (const Scene& s : scenes(size)) {
      // The photo on a background, off centre, so that every mode moves it.
      const cv::Mat image = in_frame(s.content, size + cv::Size(5, 3), {4, 0}, 0.0);
      for (CanvasPolicy policy :
           {CanvasPolicy::square, CanvasPolicy::keep, CanvasPolicy::diagonal}) {
        for (Translation mode : kModes) {
          SCOPED_TRACE(s.name + " " + size_name(size) + " " + to_string(policy) + " " +
                       to_string(mode));
          const bool exact_point = image.depth() != CV_32F;
          const test::OracleCanvas oc = test::oracle_canvas(image.size(), policy);
          const cv::Point expected_shift = oracle_shift(image, mode, 0.0, oc);
          const Orbit orbit(image, spec_with("C4", mode, policy));
          if (exact_point || mode != Translation::peak) {
            // Float points are quantised; their shift may differ only where c - t is a half.
            if (exact_point)
              EXPECT_EQ(orbit.canvas().shift, expected_shift);
            else
              EXPECT_LE(cv::norm(orbit.canvas().shift - expected_shift), 1.5);
          }
          const cv::Point shift = orbit.canvas().shift;
          EXPECT_EQ(orbit.canvas().offset, oc.offset + shift);
          EXPECT_TRUE(
              test::same_bytes(orbit.canvas_image(), oracle_centred(image, oc, shift, 0.0)));
          EXPECT_LT(orbit.geometry(0).to_element.distance(
                        Affine2::translation(oc.offset.x + shift.x, oc.offset.y + shift.y)),
                    1e-12);
          // The point lands within half a pixel of the centre on each axis.
          if (const auto t = centring_point(image, mode, 0.0)) {
            const Eigen::Vector2d moved = orbit.geometry(0).to_element.apply({t->x, t->y});
            EXPECT_LE(std::abs(moved.x() - (oc.size.width - 1) / 2.0), 0.5 + 1e-6);
            EXPECT_LE(std::abs(moved.y() - (oc.size.height - 1) / 2.0), 0.5 + 1e-6);
          }
        }
      }
    }
  }
}

// canon(g . shift_d(F)) == canon(F), and the maps compose, for one content and group.
void check_se2(const std::string& name, const cv::Mat& content, const std::string& group_name,
               Translation mode, CanvasPolicy policy, double fill, int& ambiguous, int& mapped) {
  const cv::Size frame = content.size() + cv::Size(6, 4);
  const cv::Point home(3, 2);
  const cv::Mat base_input = in_frame(content, frame, home, fill);
  const OrbitSpec spec = spec_with(group_name, mode, policy, fill);
  const test::Canonical base = test::canon(base_input, spec);
  const Group& group = spec.group;
  for (const cv::Point d :
       {cv::Point(0, 0), cv::Point(1, 0), cv::Point(-3, 2), cv::Point(2, -1), cv::Point(-1, -2)}) {
    const cv::Mat moved = in_frame(content, frame, home + d, fill);
    for (int e = 0; e < group.order(); ++e) {
      SCOPED_TRACE(name + " " + group_name + " " + to_string(mode) + " " + to_string(policy) +
                   " d=(" + std::to_string(d.x) + "," + std::to_string(d.y) +
                   ") g=" + std::to_string(e));
      // g . shift_d(F) on F's canvas, by the integer oracle.
      const std::optional<cv::Mat> turned = test::oracle_element(moved, group, e, policy, fill);
      if (!turned)
        continue;  // not a grid permutation on this canvas (keep policy, odd W - H)
      OrbitSpec turned_spec = spec;
      turned_spec.canvas = CanvasPolicy::keep;  // already on the canvas
      const test::Canonical other = test::canon(*turned, turned_spec);
      ASSERT_TRUE(test::same_bytes(other.image, base.image));
      if (base.record.ambiguous || other.record.ambiguous) {
        ++ambiguous;
        continue;
      }
      // Pixel p of F is p + d of shift_d(F) and then the oracle's turn of that on the canvas.
      const test::OracleCanvas oc = test::oracle_canvas(frame, policy);
      const test::OracleElement el = test::oracle_decompose(group, e);
      for (const cv::Point p :
           {home, home + cv::Point(content.cols - 1, 0), home + cv::Point(0, content.rows - 1),
            home + cv::Point(content.cols / 2, content.rows / 3)}) {
        const auto q =
            test::oracle_map_point(oc.size, el.mirror, el.quarter_turns, p + d + oc.offset);
        ASSERT_TRUE(q.has_value());
        const Eigen::Vector2d via_turn = other.record.to_canonical.apply({q->x, q->y});
        const Eigen::Vector2d direct = base.record.to_canonical.apply({p.x, p.y});
        EXPECT_LT((via_turn - direct).norm(), 1e-9);
      }
      EXPECT_EQ(other.record.element, group.compose(base.record.element, group.inverse(e)));
      ++mapped;
    }
  }
}

TEST(Translation, CanonIsInvariantUnderTurnsAndShiftsOfPhotographs) {
  if (!test::have_skimage())
    GTEST_SKIP() << "python3-skimage's images are missing";
  int ambiguous = 0, mapped = 0;
  const std::vector<cv::Size> sizes = {{1, 1}, {3, 5}, {5, 3}, {7, 7}, {2, 2}, {20, 13}};
  for (cv::Size size : sizes) {
    for (const Scene& s : scenes(size)) {
      for (const std::string group : {"C1", "C2", "C4", "D1", "D2", "D4"}) {
        for (Translation mode : kModes) {
          for (CanvasPolicy policy : {CanvasPolicy::square, CanvasPolicy::diagonal}) {
            check_se2(s.name + " " + size_name(size), s.content, group, mode, policy, 0.0,
                      ambiguous, mapped);
          }
        }
      }
    }
  }
  // The keep policy (a 15 x 9 frame: half turns and mirrors map it onto itself), and a fill
  // that is not 0.
  for (const Scene& s : scenes({9, 5}))
    check_se2(s.name + " 9x5", s.content, "D2", Translation::mass, CanvasPolicy::keep, 0.0,
              ambiguous, mapped);
  for (const Scene& s : scenes({8, 6}))
    check_se2(s.name + " 8x6 fill 255", s.content, "C4", Translation::foreground,
              CanvasPolicy::square, 255.0, ambiguous, mapped);
  // Tiny and symmetric crops are ambiguous; most cases are not, and their maps were checked.
  EXPECT_GT(mapped, ambiguous);
}

TEST(Translation, CanonIsInvariantOnLargeOddSizes) {
  if (!test::have_skimage())
    GTEST_SKIP() << "python3-skimage's images are missing";
  int ambiguous = 0, mapped = 0;
  for (cv::Size size : {cv::Size(225, 224), cv::Size(320, 160), cv::Size(160, 320)}) {
    const cv::Mat u8 = test::photo_sized(test::photo_names().front(), size);
    for (Translation mode : kModes)
      check_se2("photo " + size_name(size), u8, "D4", mode, CanvasPolicy::square, 0.0, ambiguous,
                mapped);
  }
  EXPECT_EQ(ambiguous, 0);
}

TEST(Translation, ShiftsAreInvariantForApproximateGroupsToo) {
  // The centred canvas is the same byte for byte, so even interpolated orbits agree exactly.
  if (!test::have_skimage())
    GTEST_SKIP() << "python3-skimage's images are missing";
  const cv::Mat content = test::photo_sized("chelsea.png", {21, 15});
  const cv::Size frame(31, 25);
  for (Translation mode : kModes) {
    for (const std::string group : {"C8", "D6", "C5"}) {
      OrbitSpec spec = spec_with(group, mode, CanvasPolicy::diagonal);
      spec.disk_mask = true;
      const test::Canonical base = test::canon(in_frame(content, frame, {5, 5}, 0.0), spec);
      for (const cv::Point d : {cv::Point(-5, 3), cv::Point(4, -5), cv::Point(1, 1)}) {
        SCOPED_TRACE(group + " " + to_string(mode));
        const test::Canonical moved =
            test::canon(in_frame(content, frame, cv::Point(5, 5) + d, 0.0), spec);
        EXPECT_TRUE(test::same_bytes(moved.image, base.image));
        EXPECT_LT((moved.record.to_canonical * Affine2::translation(d.x, d.y))
                      .distance(base.record.to_canonical),
                  1e-9);
      }
    }
  }
}

TEST(Translation, RecordsCarryTheShift) {
  const cv::Mat image = in_frame(cv::Mat(3, 3, CV_8UC1, cv::Scalar(90)), {12, 7}, {0, 4}, 0.0);
  const OrbitSpec spec = spec_with("C4", Translation::mass);
  const Orbit orbit(image, spec);
  MomentsScorer scorer;
  const TransformRecord record = canonicalize(orbit, scorer.score(orbit), scorer.name(), 1e-9);
  // Canvas 12 x 12, offset (0, 2); the block's centre (1, 5) goes to (1, 7), then to (5.5, 5.5).
  EXPECT_EQ(record.shift, cv::Point(5, -2));  // round(4.5) = 5, round(-1.5) = -2
  const nlohmann::json j = to_json(record);
  EXPECT_EQ(j.at("translation"), "mass");
  EXPECT_EQ(j.at("shift"), nlohmann::json::array({5, -2}));
  const TransformRecord back = record_from_json(j);
  EXPECT_EQ(back.shift, record.shift);
  EXPECT_EQ(back.spec.translation, Translation::mass);
  EXPECT_EQ(record_canvas(back).offset, cv::Point(5, 0));
  EXPECT_LT(back.to_canonical.distance(record.to_canonical), 1e-12);
  // The record maps the block's centre (1, 5) to the canonical centre within half a pixel.
  const Eigen::Vector2d c = back.to_canonical.apply({1, 5});
  EXPECT_LE((c - Eigen::Vector2d(5.5, 5.5)).cwiseAbs().maxCoeff(), 0.5);
  // Records without translation say nothing of it.
  const nlohmann::json plain = to_json(make_record(test::make_spec("C4"), {5, 3}, 1));
  EXPECT_FALSE(plain.contains("translation"));
  EXPECT_FALSE(plain.contains("shift"));
  EXPECT_EQ(record_from_json(plain).shift, cv::Point(0, 0));
  // Bad values are refused with the key named.
  for (const nlohmann::json& bad : {nlohmann::json::array({1.5, 0}), nlohmann::json::array({1}),
                                    nlohmann::json("5,2"), nlohmann::json::array({1, 1LL << 40})}) {
    nlohmann::json k = j;
    k["shift"] = bad;
    const std::string message = test::error_of([&] { record_from_json(k); });
    EXPECT_NE(message.find("\"shift\""), std::string::npos) << message;
  }
  nlohmann::json k = j;
  k["translation"] = "middle";
  EXPECT_NE(test::error_of([&] { record_from_json(k); }).find("'middle'"), std::string::npos);
}

TEST(Translation, AGivenShiftTurnsAFurtherImageAsTheFirst) {
  // A height map with its own, different centre of mass is moved by the colour image's shift.
  const cv::Mat colour = in_frame(cv::Mat(2, 2, CV_8UC3, cv::Scalar::all(200)), {9, 9}, {0, 0}, 0);
  const cv::Mat height = in_frame(cv::Mat(2, 2, CV_16UC1, cv::Scalar(900)), {9, 9}, {7, 7}, 0);
  const OrbitSpec spec = spec_with("C4", Translation::mass);
  const Orbit first(colour, spec);
  const Orbit second(height, spec, first.canvas().shift);
  EXPECT_EQ(first.canvas().shift, cv::Point(4, 4));
  EXPECT_EQ(second.canvas().shift, first.canvas().shift);
  EXPECT_EQ(Orbit(height, spec).canvas().shift, cv::Point(-4, -4));
  // Moved off the canvas by 4: the block at (7, 7) is cut to nothing.
  EXPECT_EQ(cv::countNonZero(second.canvas_image()), 0);
}

// A scorer whose choice flips on every call: canonicalization that is not a function.
class FlippingScorer : public Scorer {
 public:
  std::string name() const override { return "flipping"; }
  std::vector<double> score(const Orbit& orbit) override {
    std::vector<double> s(static_cast<std::size_t>(orbit.size()), 0.0);
    s[static_cast<std::size_t>(m_calls++ % orbit.size())] = 1.0;
    return s;
  }

 private:
  int m_calls = 0;
};

TEST(Translation, TheCanonAuditChecksShifts) {
  if (!test::have_skimage())
    GTEST_SKIP() << "python3-skimage's images are missing";
  const cv::Mat scene = in_frame(test::photo_sized("coffee.png", {11, 7}), {16, 12}, {1, 4}, 0);
  check::CanonAuditOptions options;
  options.spec = spec_with("D4", Translation::mass);
  MomentsScorer moments;
  const check::CanonImageResult good = check::audit_canonicalizer(scene, "scene", options, moments);
  EXPECT_EQ(good.shifts, static_cast<int>(check::audit_shifts().size()));
  EXPECT_EQ(good.invariance_failures + good.consistency_failures, 0);
  FlippingScorer flipping;
  const check::CanonImageResult bad = check::audit_canonicalizer(scene, "scene", options, flipping);
  bool shift_failure = false;
  for (const auto& f : bad.failures)
    shift_failure = shift_failure || (f.element == -1 && f.shift != cv::Point(0, 0));
  EXPECT_TRUE(shift_failure);
  EXPECT_GT(bad.invariance_failures, 0);
}

}  // namespace
}  // namespace eq
