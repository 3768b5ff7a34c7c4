#include "eq/canon.hpp"

#include <algorithm>
#include <cstring>

#include "eq/error.hpp"
#include "eq/score/scorer.hpp"

namespace eq {
namespace {

template <typename T>
int compare_typed(const cv::Mat& a, const cv::Mat& b) {
  const int n = a.cols * a.channels();
  for (int y = 0; y < a.rows; ++y) {
    const T* ra = a.ptr<T>(y);
    const T* rb = b.ptr<T>(y);
    for (int i = 0; i < n; ++i) {
      if (ra[i] < rb[i])
        return -1;
      if (rb[i] < ra[i])
        return 1;
    }
  }
  return 0;
}

}  // namespace

int compare_pixels(const cv::Mat& a, const cv::Mat& b) {
  if (a.type() != b.type() || a.size() != b.size()) {
    throw Error("cannot compare images of different types or sizes");
  }
  switch (a.depth()) {
    case CV_8U:
      return compare_typed<unsigned char>(a, b);
    case CV_16U:
      return compare_typed<unsigned short>(a, b);
    case CV_32F: {
      // Floats are ordered by their bit patterns made monotonic, so that NaNs have a place too.
      cv::Mat ia(a.size(), CV_MAKETYPE(CV_32S, a.channels()));
      cv::Mat ib(b.size(), ia.type());
      auto key = [](const cv::Mat& src, cv::Mat& dst) {
        for (int y = 0; y < src.rows; ++y) {
          const auto* in = src.ptr<std::int32_t>(y);
          auto* out = dst.ptr<std::int32_t>(y);
          for (int i = 0; i < src.cols * src.channels(); ++i) {
            // Negative: -1 - magnitude bits, so that -0.0 (key -1) sorts below +0.0 (key 0).
            out[i] =
                in[i] < 0 ? static_cast<std::int32_t>(0x7fffffffu - std::uint32_t(in[i])) : in[i];
          }
        }
      };
      key(a, ia);
      key(b, ib);
      return compare_typed<std::int32_t>(ia, ib);
    }
    default:
      throw Error("cannot compare images of OpenCV depth " + std::to_string(a.depth()));
  }
}

Selection select_element(const Orbit& orbit, const std::vector<double>& scores,
                         double tie_tolerance) {
  check_scores(scores, orbit.size(), "the scorer");
  const double best = *std::max_element(scores.begin(), scores.end());
  Selection selection;
  for (int i = 0; i < orbit.size(); ++i) {
    if (scores[static_cast<std::size_t>(i)] >= best - tie_tolerance)
      selection.tied.push_back(i);
  }
  selection.element = selection.tied.front();
  for (std::size_t k = 1; k < selection.tied.size(); ++k) {
    const int candidate = selection.tied[k];
    if (compare_pixels(orbit.element(candidate), orbit.element(selection.element)) < 0) {
      selection.element = candidate;
    }
  }
  if (orbit.size() > 1) {
    double runner_up = -std::numeric_limits<double>::infinity();
    bool seen_best = false;
    for (double s : scores) {
      if (s == best && !seen_best) {
        seen_best = true;
        continue;
      }
      runner_up = std::max(runner_up, s);
    }
    selection.margin = best - runner_up;
    selection.ambiguous = *selection.margin <= tie_tolerance;
  }
  return selection;
}

TransformRecord canonicalize(const Orbit& orbit, const std::vector<double>& scores,
                             const std::string& scorer_name, double tie_tolerance) {
  const Selection selection = select_element(orbit, scores, tie_tolerance);
  TransformRecord record = make_record(orbit.spec(), orbit.canvas(), selection.element);
  record.scorer = scorer_name;
  record.scores = scores;
  record.margin = selection.margin;
  record.ambiguous = selection.ambiguous;
  record.tie_tolerance = tie_tolerance;
  return record;
}

double effective_tie_tolerance(const Scorer& scorer, const std::vector<double>& scores,
                               double requested) {
  return std::max(requested, scorer.tie_floor(scores));
}

TransformRecord canonicalize(const Orbit& orbit, const std::vector<double>& scores,
                             const Scorer& scorer, double requested_tolerance) {
  return canonicalize(orbit, scores, scorer.name(),
                      effective_tie_tolerance(scorer, scores, requested_tolerance));
}

}  // namespace eq
