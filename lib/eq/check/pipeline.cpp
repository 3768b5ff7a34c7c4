#include "eq/check/pipeline.hpp"

#include <cstdio>

#include "eq/canon.hpp"

namespace eq::check {

Canonicalized canonicalize_orbit(const Orbit& orbit, Scorer& scorer, double tie_tolerance) {
  const std::vector<double> scores = scorer.score(orbit);
  Canonicalized out;
  out.record = canonicalize(orbit, scores, scorer, tie_tolerance);
  out.image = orbit.element(out.record.element);
  return out;
}

Canonicalized canonicalize_image(const cv::Mat& image, const OrbitSpec& spec, Scorer& scorer,
                                 double tie_tolerance) {
  const Orbit orbit(image, spec);
  return canonicalize_orbit(orbit, scorer, tie_tolerance);
}

OrbitSpec turned_spec(const OrbitSpec& spec) {
  OrbitSpec turned = spec;
  turned.canvas = CanvasPolicy::keep;
  return turned;
}

OrbitSpec input_orbit_spec(const OrbitSpec& spec) {
  OrbitSpec plain = spec;
  if (spec.translation != Translation::none) {
    plain.translation = Translation::none;
    plain.disk_mask = false;
  }
  return plain;
}

bool orbit_exact(const OrbitSpec& spec, cv::Size input) {
  for (int i = 0; i < spec.group.order(); ++i) {
    if (!element_geometry(spec, input, i).exact)
      return false;
  }
  return true;
}

std::string describe_element(const Group& group, int index) {
  const double degrees = group.angle(index) * 180.0 / 3.14159265358979323846;
  char angle[32];
  std::snprintf(angle, sizeof angle, "%.4g deg", degrees);
  const bool mirror = group.element(index).mirror;
  return std::to_string(index) + " (" + (mirror ? "mirror, then " : "") + angle + ")";
}

}  // namespace eq::check
