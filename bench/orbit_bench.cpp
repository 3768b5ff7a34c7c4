// Kernels of the canonicalization path on a 224x224 RGB image: one orbit element, the whole
// built-in scoring of an orbit, and a full canonicalization (orbit, scores, tie rule, record).
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>

#include "eq/canon.hpp"
#include "eq/orbit.hpp"
#include "eq/score/moments.hpp"

namespace {

cv::Mat random_image(int width, int height, int type) {
  cv::Mat image(height, width, type);
  cv::randu(image, cv::Scalar::all(0), cv::Scalar::all(255));
  return image;
}

eq::OrbitSpec spec_for(const char* group) {
  eq::OrbitSpec spec;
  spec.group = eq::Group::parse(group);
  return spec;
}

void BM_QuarterTurn(benchmark::State& state) {
  const cv::Mat image = random_image(224, 224, CV_8UC3);
  const eq::OrbitSpec spec = spec_for("C4");
  const eq::Canvas canvas = eq::make_canvas(image.size(), spec.canvas);
  for (auto _ : state)
    benchmark::DoNotOptimize(eq::act_on_canvas(image, spec, canvas, 1).data);
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(image.total() * 3));
}
BENCHMARK(BM_QuarterTurn);

void BM_Turn45Bilinear(benchmark::State& state) {
  const cv::Mat image = random_image(224, 224, CV_8UC3);
  const eq::OrbitSpec spec = spec_for("C8");
  const eq::Canvas canvas = eq::make_canvas(image.size(), spec.canvas);
  for (auto _ : state)
    benchmark::DoNotOptimize(eq::act_on_canvas(image, spec, canvas, 1).data);
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(image.total() * 3));
}
BENCHMARK(BM_Turn45Bilinear);

void BM_MomentsScoreC4(benchmark::State& state) {
  const cv::Mat image = random_image(224, 224, CV_8UC3);
  eq::MomentsScorer scorer;
  for (auto _ : state) {
    const eq::Orbit orbit(image, spec_for("C4"));
    benchmark::DoNotOptimize(scorer.score(orbit));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_MomentsScoreC4);

void BM_CanonicalizeD4(benchmark::State& state) {
  const cv::Mat image = random_image(224, 224, CV_8UC3);
  eq::MomentsScorer scorer;
  for (auto _ : state) {
    const eq::Orbit orbit(image, spec_for("D4"));
    const auto record = eq::canonicalize(orbit, scorer.score(orbit), "moments", 1e-9);
    benchmark::DoNotOptimize(orbit.element(record.element).data);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CanonicalizeD4);

}  // namespace
