#include "eq/check/scorer_audit.hpp"

#include <gtest/gtest.h>

#include "eq/check/pipeline.hpp"
#include "eq/check/report.hpp"
#include "eq/score/moments.hpp"
#include "test_support.hpp"

namespace eq::check {
namespace {

// The element k with g_j . (g . I) == g_k . I, found by comparing images: the brute-force
// oracle of permuted_index. `image` must have distinct pixels so that k is unique.
int oracle_permuted_index(const cv::Mat& image, const OrbitSpec& spec, int g, int j) {
  const Orbit orbit(image, spec);
  const Orbit turned(orbit.element(g), turned_spec(spec));
  int found = -1, matches = 0;
  for (int k = 0; k < orbit.size(); ++k) {
    if (test::same_bytes(turned.element(j), orbit.element(k))) {
      found = k;
      ++matches;
    }
  }
  EXPECT_EQ(matches, 1) << "g " << g << " j " << j;
  return found;
}

TEST(CheckScorerAudit, ThePermutationMatchesABruteForceOracle) {
  for (const char* name : {"C2", "C4", "D1", "D2", "D4"}) {
    for (const cv::Size size : {cv::Size(3, 5), cv::Size(5, 3), cv::Size(7, 7), cv::Size(2, 2)}) {
      const OrbitSpec spec = test::make_spec(name);
      const cv::Mat image = test::label_image(size);
      for (int g = 0; g < spec.group.order(); ++g) {
        for (int j = 0; j < spec.group.order(); ++j) {
          EXPECT_EQ(permuted_index(spec.group, g, j), oracle_permuted_index(image, spec, g, j))
              << name << " " << size << " g " << g << " j " << j;
        }
      }
    }
  }
}

TEST(CheckScorerAudit, TheOrderOfTheProductMattersForDihedralGroups) {
  // s_j(g.I) is s_{j g}(I), not s_{g^-1 j}(I) (the activations' identity): in D4 they differ.
  const Group d4 = Group::parse("D4");
  const cv::Mat image = test::label_image({5, 5});
  const OrbitSpec spec = test::make_spec("D4");
  int differ = 0;
  for (int g = 0; g < 8; ++g) {
    for (int j = 0; j < 8; ++j) {
      if (d4.compose(d4.inverse(g), j) != permuted_index(d4, g, j)) {
        ++differ;
        EXPECT_EQ(permuted_index(d4, g, j), oracle_permuted_index(image, spec, g, j));
      }
    }
  }
  EXPECT_GT(differ, 0);
}

TEST(CheckScorerAudit, TheMomentsScorerIsExactlyEquivariantOnPhotos) {
  MomentsScorer scorer;
  for (const char* group : {"C1", "C2", "C4", "D1", "D2", "D4"}) {
    ScorerAuditOptions options;
    options.spec = test::make_spec(group);
    ScorerAuditor auditor(options, scorer);
    for (const cv::Size size : {cv::Size(225, 224), cv::Size(320, 160), cv::Size(3, 5)})
      auditor.add_image(test::photo_sized("chelsea.png", size), "chelsea");
    auditor.add_image(test::photo("camera.png"), "camera");
    const ScorerAudit& audit = auditor.result();
    EXPECT_EQ(audit.images, 4) << group;
    EXPECT_EQ(audit.violations(), 0) << group;
    ASSERT_EQ(audit.elements.size(), static_cast<std::size_t>(Group::parse(group).order()));
    for (const auto& e : audit.elements) {
      EXPECT_EQ(e.cases, 4) << group;
      EXPECT_EQ(e.max_deviation, 0.0) << group << " element " << e.element;
    }
  }
}

// An orientation network wired wrongly: its activations a_j ("I looks like orientation j") are
// equivariant, but they are returned as scores without s_i = a_{i^-1}.
class ActivationsAsScores : public Scorer {
 public:
  std::string name() const override { return "activations-as-scores"; }
  std::vector<double> score(const Orbit& orbit) override {
    const std::vector<double> s = m_moments.score(orbit);
    std::vector<double> a(s.size());
    for (int j = 0; j < orbit.size(); ++j)
      a[static_cast<std::size_t>(j)] = s[static_cast<std::size_t>(orbit.group().inverse(j))];
    return a;
  }

 private:
  MomentsScorer m_moments;
};

TEST(CheckScorerAudit, ActivationsTakenForScoresAreCaughtPerElement) {
  ActivationsAsScores scorer;
  ScorerAuditOptions options;
  options.spec = test::make_spec("C4");
  ScorerAuditor auditor(options, scorer);
  auditor.add_image(test::photo_sized("astronaut.png", {64, 48}), "astronaut");
  auditor.add_image(test::photo_sized("coffee.png", {33, 40}), "coffee");
  const ScorerAudit& audit = auditor.result();
  // a_j(g.I) = a_{j-g}(I) while s_{j+g} is expected: equal exactly when 2g = 0 (mod 4).
  EXPECT_EQ(audit.elements[0].beyond, 0);
  EXPECT_EQ(audit.elements[2].beyond, 0);
  EXPECT_EQ(audit.elements[0].max_deviation, 0.0);
  EXPECT_EQ(audit.elements[2].max_deviation, 0.0);
  EXPECT_EQ(audit.elements[1].beyond, 2);
  EXPECT_EQ(audit.elements[3].beyond, 2);
  EXPECT_GT(audit.elements[1].max_deviation, 1e-3);
  EXPECT_EQ(audit.violations(), 4);
  // The worst case is a real pair of scores whose difference is the deviation.
  const ElementDeviation& worst = audit.elements[1];
  EXPECT_DOUBLE_EQ(std::abs(worst.found - worst.expected), worst.max_deviation);
  EXPECT_FALSE(worst.worst_image.empty());
  const nlohmann::json report = to_json(audit);
  EXPECT_EQ(report["check"], "scorer");
  EXPECT_EQ(report["pass"], false);
  EXPECT_EQ(report["elements"][1]["worst"]["jg"],
            permuted_index(audit.options.spec.group, 1, worst.worst_index));
}

TEST(CheckScorerAudit, AScorerThatReadsTheOrbitInAFixedOrderIsNotEquivariantUnderD4) {
  // Scores every element by the brightness of element 0's i-th row: ignores the element images.
  class FixedRows : public Scorer {
   public:
    std::string name() const override { return "fixed-rows"; }
    std::vector<double> score(const Orbit& orbit) override {
      std::vector<double> s;
      const cv::Mat& first = orbit.element(0);
      for (int i = 0; i < orbit.size(); ++i)
        s.push_back(cv::sum(first.row(i % first.rows))[0]);
      return s;
    }
  } scorer;
  ScorerAuditOptions options;
  options.spec = test::make_spec("D4");
  ScorerAuditor auditor(options, scorer);
  auditor.add_image(test::photo_sized("chelsea.png", {30, 30}), "chelsea");
  EXPECT_GT(auditor.result().violations(), 0);
  EXPECT_EQ(auditor.result().elements[0].beyond, 0);  // the identity permutes nothing
}

TEST(CheckScorerAudit, AnInterpolatedOrbitDeviatesALittle) {
  MomentsScorer scorer;
  ScorerAuditOptions options;
  options.spec = test::make_spec("C8", CanvasPolicy::diagonal);
  ScorerAuditor auditor(options, scorer);
  auditor.add_image(test::photo_sized("chelsea.png", {64, 48}), "chelsea");
  const ScorerAudit& audit = auditor.result();
  EXPECT_EQ(audit.inexact_images, 1);
  // The default: the inexact tolerance plus 1e-5 of the largest score magnitude (at most 1 for
  // the moments scorer, whose scores are cosines scaled by at most 1).
  EXPECT_GT(audit.max_tolerance, kInexactScoreTolerance);
  EXPECT_LE(audit.max_tolerance, kInexactScoreTolerance + kRelativeScoreTolerance);
  double largest = 0.0;
  for (const auto& e : audit.elements)
    largest = std::max(largest, e.max_deviation);
  EXPECT_GT(largest, 0.0);
  EXPECT_LT(largest, 0.05);  // scores are centroid offsets in canvas widths
  EXPECT_EQ(audit.elements[0].max_deviation, 0.0);

  options.tolerance = 0.0;
  ScorerAuditor strict(options, scorer);
  strict.add_image(test::photo_sized("chelsea.png", {64, 48}), "chelsea");
  EXPECT_GT(strict.result().violations(), 0);
}

}  // namespace
}  // namespace eq::check
