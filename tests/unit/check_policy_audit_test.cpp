#include "eq/check/policy_audit.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <opencv2/imgproc.hpp>

#include "eq/check/report.hpp"
#include "eq/error.hpp"
#include "eq/score/moments.hpp"

namespace eq::check {
namespace {

using Json = nlohmann::ordered_json;

// A policy computed in process: a fake at the seam where eq-check runs a command.
class FakePolicy : public Policy {
 public:
  explicit FakePolicy(std::function<Json(const cv::Mat&)> f) : m_f(std::move(f)) {}
  Json act(const cv::Mat& image, const std::string& context) override {
    ++m_runs;
    m_contexts.push_back(context);
    return m_f(image);
  }
  int runs() const override { return m_runs; }
  std::vector<std::string> m_contexts;

 private:
  std::function<Json(const cv::Mat&)> m_f;
  int m_runs = 0;
};

cv::Mat scene() {
  cv::Mat image(12, 16, CV_8UC3);
  cv::RNG rng(11);
  rng.fill(image, cv::RNG::UNIFORM, 0, 30);
  cv::rectangle(image, cv::Rect(2, 2, 3, 7), cv::Scalar(230, 210, 190), cv::FILLED);
  cv::rectangle(image, cv::Rect(2, 7, 7, 2), cv::Scalar(230, 210, 190), cv::FILLED);
  return image;
}

// The intensity centroid [x, y]: equivariant under every grid permutation.
Json centroid(const cv::Mat& image) {
  cv::Mat grey;
  cv::cvtColor(image, grey, cv::COLOR_RGB2GRAY);
  const cv::Moments m = cv::moments(grey);
  return {{"pick", {m.m10 / m.m00, m.m01 / m.m00}}};
}

// The same answer whatever the image: not equivariant at all.
Json fixed(const cv::Mat&) {
  return {{"pick", {1.0, 2.0}}, {"angle", 0.3}, {"gripper", 1}};
}

// Says whether the bright block is in the left half: an "invariant" field that is not.
Json left_or_right(const cv::Mat& image) {
  const double x = centroid(image)["pick"][0].get<double>();
  return {{"gripper", x < (image.cols - 1) / 2.0 ? "left" : "right"}};
}

action::Schema audit_schema() {
  return action::Schema::from_json(Json::parse(
      R"({"fields":[{"path":"/pick","type":"pixel_point"},{"path":"/angle","type":"planar_angle"},
                    {"path":"/gripper","type":"invariant"}]})"));
}

PolicyAuditOptions options(const std::string& group, bool raw) {
  PolicyAuditOptions o;
  o.spec.group = Group::parse(group);
  o.raw = raw;
  return o;
}

PolicyAudit audit(const std::string& group, bool raw, const action::Schema& s,
                  std::function<Json(const cv::Mat&)> f, int* runs = nullptr) {
  FakePolicy policy(std::move(f));
  MomentsScorer scorer;
  PolicyAuditor auditor(options(group, raw), s, policy, scorer);
  auditor.add_image(scene(), "scene.png");
  if (runs)
    *runs = policy.runs();
  return auditor.result();
}

const FieldStatistics& field(const PolicyAudit& a, const std::string& path) {
  for (const auto& f : a.fields) {
    if (f.path() == path)
      return f;
  }
  throw std::runtime_error("no field " + path);
}

TEST(CheckPolicyAudit, AnEquivariantPolicyPassesRawAndWrapped) {
  const auto s = action::Schema::from_shorthands({"/pick=pixel_point"});
  for (const char* group : {"C4", "D4"}) {
    for (bool raw : {true, false}) {
      int runs = 0;
      const auto a = audit(group, raw, s, centroid, &runs);
      EXPECT_EQ(a.violations(), 0) << group << raw;
      EXPECT_EQ(a.images, 1);
      EXPECT_EQ(a.cases, Group::parse(group).order());
      EXPECT_EQ(runs, 1 + Group::parse(group).order());
      ASSERT_EQ(a.fields.size(), 1u);
      EXPECT_LT(field(a, "/pick").max(), 1e-9);
      EXPECT_EQ(field(a, "/pick").max_tolerance(), kExactPixelTolerance);
    }
  }
}

TEST(CheckPolicyAudit, AConstantPolicyFailsRawAndPassesWrapped) {
  const auto raw = audit("C4", true, audit_schema(), fixed);
  EXPECT_GT(raw.violations(), 0);
  // Element 0 of a non-square image is the image on its square canvas: the constant point
  // is then 2 px off too, so every element fails for /pick.
  EXPECT_EQ(field(raw, "/pick").beyond(), 4);
  EXPECT_EQ(field(raw, "/angle").beyond(), 3);  // the identity turns no angle
  EXPECT_NEAR(field(raw, "/angle").max(), 3.14159265358979, 1e-9);
  EXPECT_EQ(field(raw, "/gripper").beyond(), 0);
  ASSERT_TRUE(field(raw, "/angle").worst());
  EXPECT_EQ(field(raw, "/angle").worst()->element, 2);
  EXPECT_EQ(field(raw, "/angle").worst_detail()["found"]["angle"], 0.3);

  const auto wrapped = audit("C4", false, audit_schema(), fixed);
  EXPECT_EQ(wrapped.violations(), 0);
  for (const auto& f : wrapped.fields)
    EXPECT_LT(f.max(), 1e-9) << f.path();
  const auto dihedral = audit("D4", false, audit_schema(), fixed);
  EXPECT_EQ(dihedral.violations(), 0);
}

TEST(CheckPolicyAudit, AnInvariantFieldThatChangesIsAViolation) {
  const auto s = action::Schema::from_shorthands({"/gripper=invariant"});
  const auto raw = audit("C4", true, s, left_or_right);
  EXPECT_GT(field(raw, "/gripper").beyond(), 0);
  EXPECT_EQ(field(raw, "/gripper").unit(), action::Unit::none);
  EXPECT_EQ(field(raw, "/gripper").max_tolerance(), 0.0);
  EXPECT_EQ(audit("C4", false, s, left_or_right).violations(), 0);
}

TEST(CheckPolicyAudit, InterpolatedOrbitsGetThePixelToleranceOfOne) {
  const auto s = action::Schema::from_shorthands({"/pick=pixel_point"});
  FakePolicy policy(centroid);
  MomentsScorer scorer;
  PolicyAuditOptions o = options("C8", true);
  o.spec.canvas = CanvasPolicy::diagonal;
  PolicyAuditor auditor(o, s, policy, scorer);
  auditor.add_image(scene(), "scene.png");
  const auto a = auditor.result();
  EXPECT_EQ(a.inexact_images, 1);
  EXPECT_EQ(field(a, "/pick").max_tolerance(), kInexactPixelTolerance);
  EXPECT_EQ(a.violations(), 0);
  EXPECT_GT(field(a, "/pick").max(), 0.0);  // interpolation moves the centroid a little
}

TEST(CheckPolicyAudit, GivenTolerancesOverrideTheDefaults) {
  const auto s = action::Schema::from_shorthands({"/pick=pixel_point"});
  FakePolicy policy(fixed);
  MomentsScorer scorer;
  PolicyAuditOptions o = options("C4", true);
  o.tolerances.pixels = 100.0;
  PolicyAuditor auditor(o, s, policy, scorer);
  auditor.add_image(scene(), "scene.png");
  EXPECT_EQ(auditor.result().violations(), 0);
}

TEST(CheckPolicyAudit, AFailingPolicyNamesTheImageAndTheElement) {
  const auto s = action::Schema::from_shorthands({"/pick=pixel_point"});
  FakePolicy counting(centroid);
  MomentsScorer scorer;
  PolicyAuditor auditor(options("C4", true), s, counting, scorer);
  auditor.add_image(scene(), "scene.png");
  EXPECT_EQ(counting.m_contexts.front(), "'scene.png' as given");
  EXPECT_EQ(counting.m_contexts.back(), "'scene.png' turned by element 3 (270 deg)");

  FakePolicy wrapped(centroid);
  PolicyAuditor wrapped_auditor(options("C4", false), s, wrapped, scorer);
  wrapped_auditor.add_image(scene(), "scene.png");
  EXPECT_EQ(wrapped.m_contexts[1],
            "the canonical image of 'scene.png' turned by element 0 (0 deg)");

  FakePolicy missing([](const cv::Mat&) { return Json{{"place", {0, 0}}}; });
  PolicyAuditor bad(options("C4", false), s, missing, scorer);
  try {
    bad.add_image(scene(), "scene.png");
    FAIL() << "no exception";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'scene.png' as given"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("/pick"), std::string::npos) << e.what();
  }
}

TEST(CheckPolicyAudit, ReportsSayPassOrFail) {
  const auto failing = audit("C4", true, audit_schema(), fixed);
  std::ostringstream text;
  print_report(failing, text);
  EXPECT_NE(text.str().find("verdict: FAIL"), std::string::npos) << text.str();
  EXPECT_NE(text.str().find("worst /angle: scene.png, element 2 (180 deg): expected"),
            std::string::npos)
      << text.str();
  const auto json = to_json(failing);
  EXPECT_EQ(json["pass"], false);
  EXPECT_EQ(json["mode"], "raw");
  EXPECT_EQ(json["fields"][1]["path"], "/angle");
  EXPECT_EQ(json["fields"][1]["worst"]["found"], 0.3);

  const auto passing = audit("C4", false, audit_schema(), fixed);
  std::ostringstream ok;
  print_report(passing, ok);
  EXPECT_NE(ok.str().find("verdict: pass"), std::string::npos) << ok.str();
  EXPECT_EQ(to_json(passing)["pass"], true);
}

}  // namespace
}  // namespace eq::check
