#include "eq/check/canon_audit.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "eq/check/margins.hpp"
#include "eq/check/pipeline.hpp"
#include "eq/check/report.hpp"
#include "eq/error.hpp"
#include "eq/score/moments.hpp"
#include "io_support.hpp"
#include "test_support.hpp"

namespace eq::check {
namespace {

// A 16 x 12 RGB scene with an L-shaped block off centre and some texture: no symmetry.
cv::Mat asymmetric_scene() {
  cv::Mat image(12, 16, CV_8UC3);
  cv::RNG rng(7);
  rng.fill(image, cv::RNG::UNIFORM, 0, 40);
  cv::rectangle(image, cv::Rect(2, 2, 3, 7), cv::Scalar(220, 200, 180), cv::FILLED);
  cv::rectangle(image, cv::Rect(2, 7, 7, 2), cv::Scalar(220, 200, 180), cv::FILLED);
  return image;
}

// A scorer that always picks element 0: canonicalization that does nothing.
class IdentityScorer : public Scorer {
 public:
  std::string name() const override { return "identity"; }
  std::vector<double> score(const Orbit& orbit) override {
    std::vector<double> s(static_cast<std::size_t>(orbit.size()), 0.0);
    s[0] = 1.0;
    return s;
  }
};

CanonAuditOptions options_for(const std::string& group, CanvasPolicy canvas) {
  CanonAuditOptions o;
  o.spec.group = Group::parse(group);
  o.spec.canvas = canvas;
  return o;
}

TEST(CheckCanonAudit, AnExactGroupIsInvariantAndConsistent) {
  MomentsScorer scorer;
  for (const char* group : {"C1", "C2", "C4", "D1", "D2", "D4"}) {
    const auto r = audit_canonicalizer(asymmetric_scene(), "scene.png",
                                       options_for(group, CanvasPolicy::square), scorer);
    EXPECT_TRUE(r.exact) << group;
    EXPECT_EQ(r.elements, Group::parse(group).order()) << group;
    EXPECT_EQ(r.invariance_failures, 0) << group;
    EXPECT_EQ(r.consistency_failures, 0) << group;
    EXPECT_EQ(r.ambiguous, 0) << group;
    EXPECT_EQ(r.max_difference, 0.0) << group;
    EXPECT_TRUE(r.failures.empty()) << group;
    if (Group::parse(group).order() > 1) {
      ASSERT_TRUE(r.min_margin) << group;
      EXPECT_GT(*r.min_margin, 0.0) << group;
    }
  }
}

TEST(CheckCanonAudit, ABrokenScorerIsCaught) {
  IdentityScorer scorer;
  const auto r = audit_canonicalizer(asymmetric_scene(), "scene.png",
                                     options_for("C4", CanvasPolicy::square), scorer);
  EXPECT_EQ(r.invariance_failures, 3);
  EXPECT_EQ(r.consistency_failures, 3);
  ASSERT_EQ(r.failures.size(), 6u);
  EXPECT_EQ(r.failures[0].element, 1);
  EXPECT_EQ(r.failures[0].property, "invariance");
  EXPECT_GT(r.failures[0].difference, 0.0);
  EXPECT_EQ(r.failures[1].property, "consistency");
  EXPECT_EQ(r.failures[1].expected_g_est, 1);  // g * g_est(I) = r^1 * e
  EXPECT_EQ(r.failures[1].found_g_est, 0);
  CanonAudit audit;
  audit.images.push_back(r);
  EXPECT_EQ(audit.violations(), 6);
  EXPECT_EQ(verdict_status(audit.violations()), kExitViolation);
}

TEST(CheckCanonAudit, ASymmetricImageIsAmbiguousButStillInvariant) {
  MomentsScorer scorer;
  const cv::Mat flat(10, 10, CV_8UC1, cv::Scalar(50));
  const auto r =
      audit_canonicalizer(flat, "flat.png", options_for("D4", CanvasPolicy::square), scorer);
  EXPECT_EQ(r.ambiguous, 8);
  EXPECT_EQ(r.invariance_failures, 0);
  EXPECT_EQ(r.consistency_failures, 0);
  ASSERT_TRUE(r.min_margin);
  EXPECT_EQ(*r.min_margin, 0.0);
}

TEST(CheckCanonAudit, AnInterpolatedOrbitIsJudgedByMeanDifference) {
  MomentsScorer scorer;
  CanonAuditOptions o = options_for("C8", CanvasPolicy::diagonal);
  o.image_tolerance = 255.0;
  const auto loose = audit_canonicalizer(asymmetric_scene(), "scene.png", o, scorer);
  EXPECT_FALSE(loose.exact);
  EXPECT_EQ(loose.elements, 8);
  EXPECT_EQ(loose.invariance_failures, 0);
  EXPECT_GT(loose.max_difference, 0.0);
  o.image_tolerance = 0.0;
  const auto strict = audit_canonicalizer(asymmetric_scene(), "scene.png", o, scorer);
  EXPECT_GT(strict.invariance_failures, 0);
  EXPECT_EQ(strict.max_difference, loose.max_difference);
}

TEST(CheckCanonAudit, ANonSquareImageOnTheKeepCanvasWithOddDifferenceIsInexact) {
  MomentsScorer scorer;
  const cv::Mat image = asymmetric_scene()(cv::Rect(0, 0, 15, 12)).clone();
  CanonAuditOptions o = options_for("C4", CanvasPolicy::keep);
  EXPECT_FALSE(audit_canonicalizer(image, "odd.png", o, scorer).exact);
  EXPECT_TRUE(audit_canonicalizer(asymmetric_scene(), "even.png", o, scorer).exact);
}

TEST(CheckCanonAudit, MeanAbsoluteDifference) {
  const cv::Mat a(2, 2, CV_8UC1, cv::Scalar(10));
  cv::Mat b = a.clone();
  EXPECT_EQ(mean_absolute_difference(a, b), 0.0);
  b.at<unsigned char>(0, 0) = 14;
  EXPECT_DOUBLE_EQ(mean_absolute_difference(a, b), 1.0);
  EXPECT_EQ(mean_absolute_difference(a, cv::Mat(2, 3, CV_8UC1)),
            std::numeric_limits<double>::infinity());
  EXPECT_EQ(mean_absolute_difference(a, cv::Mat(2, 2, CV_16UC1)),
            std::numeric_limits<double>::infinity());
}

TEST(CheckCanonAudit, TurnedCopiesKeepTheirCanvas) {
  OrbitSpec spec;
  spec.canvas = CanvasPolicy::diagonal;
  EXPECT_EQ(turned_spec(spec).canvas, CanvasPolicy::keep);
  EXPECT_EQ(describe_element(Group::parse("C4"), 3), "3 (270 deg)");
  EXPECT_EQ(describe_element(Group::parse("D4"), 5), "5 (mirror, then 90 deg)");
  EXPECT_EQ(describe_element(Group::parse("C8"), 1), "1 (45 deg)");
}

TEST(CheckCanonAudit, EveryRecordsMarginIsKeptAndTheTiesListed) {
  MomentsScorer scorer;
  const auto r = audit_canonicalizer(asymmetric_scene(), "scene.png",
                                     options_for("D4", CanvasPolicy::square), scorer);
  ASSERT_EQ(r.margins.size(), 9u);  // I and its 8 turned copies
  ASSERT_TRUE(r.margin);
  EXPECT_EQ(r.margins[0], *r.margin);
  for (double m : r.margins)
    EXPECT_EQ(m, *r.margin);  // exact: the scores are permuted, so every margin is the same
  EXPECT_EQ(r.tied, std::vector<int>{r.element});
  EXPECT_FALSE(r.input_ambiguous);
  EXPECT_TRUE(r.ambiguous_elements.empty());

  const cv::Mat flat(10, 10, CV_8UC1, cv::Scalar(50));
  const auto f =
      audit_canonicalizer(flat, "flat.png", options_for("C4", CanvasPolicy::square), scorer);
  EXPECT_TRUE(f.input_ambiguous);
  EXPECT_EQ(f.tied, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(f.ambiguous_elements, (std::vector<int>{0, 1, 2, 3}));

  CanonAudit audit;
  audit.options = options_for("C4", CanvasPolicy::square);
  audit.images = {r, f};
  const nlohmann::json report = to_json(audit);
  EXPECT_EQ(report["ambiguous_images"], nlohmann::json::array({"flat.png"}));
  EXPECT_EQ(report["margins"]["count"], 14);
  EXPECT_EQ(report["margins"]["histogram"][0]["count"], 5);  // flat.png's five zero margins
  EXPECT_EQ(report["margins"]["quantiles"]["p0"], 0.0);
  std::ostringstream text;
  print_report(audit, text);
  EXPECT_NE(text.str().find("ambiguous: flat.png: margin 0, elements 0 1 2 3 tied"),
            std::string::npos)
      << text.str();
  EXPECT_NE(text.str().find("margins over 14 records:"), std::string::npos) << text.str();
}

TEST(CheckCanonAudit, TheMarginDistributionByHand) {
  const std::vector<double> margins = {0.0, 1e-12, 5e-7, 2e-3, 0.5, 0.5, 3.0};
  const MarginDistribution d = margin_distribution(margins, 1e-9);
  EXPECT_EQ(d.count, 7);
  // Bins: <=1e-9, (1e-9,1e-6], (1e-6,1e-5], (1e-5,1e-4], (1e-4,1e-3], (1e-3,1e-2], (1e-2,0.1],
  // (0.1,1], (1,inf).
  ASSERT_EQ(d.bins.size(), 9u);
  std::vector<long> counts;
  for (const auto& b : d.bins)
    counts.push_back(b.count);
  EXPECT_EQ(counts, (std::vector<long>{2, 1, 0, 0, 0, 1, 0, 2, 1}));
  EXPECT_EQ(d.bins[0].high, 1e-9);
  EXPECT_EQ(d.bins[1].low, 1e-9);
  EXPECT_TRUE(std::isinf(d.bins.back().high));
  ASSERT_EQ(d.quantiles.size(), 7u);
  EXPECT_EQ(d.quantiles[0].second, 0.0);
  EXPECT_EQ(d.quantiles[3].second, 2e-3);  // the median of 7 values is the 4th
  EXPECT_EQ(d.quantiles[6].second, 3.0);
  // A large tie tolerance swallows the small decades.
  EXPECT_EQ(margin_distribution(margins, 0.05).bins.size(), 4u);
}

TEST(CheckCanonAudit, ImagesFromARecordStream) {
  const std::string dir = iotest::temp_dir();
  std::filesystem::create_directories(dir + "/obs");
  cv::Mat bgr;
  cv::cvtColor(asymmetric_scene(), bgr, cv::COLOR_RGB2BGR);
  cv::imwrite(dir + "/obs/a.png", bgr);
  iotest::write_file(dir + "/records.jsonl",
                     "{\"image\": \"obs/a.png\", \"action\": {}}\n\n"
                     "{\"frame\": {\"rgb\": \"" +
                         dir + "/obs/a.png\"}, \"image\": \"obs/a.png\"}\n");
  MomentsScorer scorer;
  InputSet inputs;
  inputs.records = dir + "/records.jsonl";
  const CanonAudit audit = run_canon_audit(inputs, options_for("C4", CanvasPolicy::square), scorer);
  ASSERT_EQ(audit.images.size(), 2u);
  EXPECT_EQ(audit.images[0].image, "obs/a.png");
  EXPECT_EQ(audit.images[0].size, cv::Size(16, 12));
  EXPECT_EQ(audit.violations(), 0);

  inputs.image_field = "/frame/rgb";  // the first record has no such field
  const std::string message = test::error_of(
      [&] { run_canon_audit(inputs, options_for("C4", CanvasPolicy::square), scorer); });
  EXPECT_NE(message.find("line 1 has no image path at '/frame/rgb'"), std::string::npos) << message;
  inputs.image_field = "image";
  EXPECT_THROW(run_canon_audit(inputs, options_for("C4", CanvasPolicy::square), scorer),
               UsageError);
}

TEST(CheckCanonAudit, RelativeRecordPaths) {
  EXPECT_EQ(resolve_record_path("obs/a.png", "/data/run/records.jsonl", ""), "/data/run/obs/a.png");
  EXPECT_EQ(resolve_record_path("obs/a.png", "/data/run/records.jsonl", "/elsewhere"),
            "/elsewhere/obs/a.png");
  EXPECT_EQ(resolve_record_path("/abs/a.png", "/data/run/records.jsonl", "/elsewhere"),
            "/abs/a.png");
  EXPECT_EQ(resolve_record_path("obs/a.png", "-", ""), "obs/a.png");
  EXPECT_EQ(resolve_record_path("a.png", "records.jsonl", ""), "a.png");
}

}  // namespace
}  // namespace eq::check
