#pragma once
// The canonicalization pipeline as the audits run it, in process.
//
// canonicalize_image() does what eq-canon does for one image: the orbit, the scores, the
// argmax with the tie rule, the record and the canonical image.
//
// The audits canonicalize turned copies g . I. Such a copy is already drawn on the orbit's
// canvas, so it is canonicalized with the same options except the canvas policy, which becomes
// `keep` (turned_spec): for the square policy this changes nothing (the copy is square), and for
// the diagonal policy it keeps the copy from being padded a second time, so that canon(g . I)
// and canon(I) have the same size and can be compared.
//
// With a translation canonicalizer the orbit's elements are turns of the *centred* canvas,
// which may have cut pixels off; the turned copies are then drawn from the orbit of the input
// as given (input_orbit_spec: no shift, no mask), so that g . I holds all of I.

#include <opencv2/core.hpp>
#include <string>

#include "eq/orbit.hpp"
#include "eq/record.hpp"
#include "eq/score/scorer.hpp"

namespace eq::check {

struct Canonicalized {
  cv::Mat image;  // I_c = g_i* . I
  TransformRecord record;
};

Canonicalized canonicalize_image(const cv::Mat& image, const OrbitSpec& spec, Scorer& scorer,
                                 double tie_tolerance);
Canonicalized canonicalize_orbit(const Orbit& orbit, Scorer& scorer, double tie_tolerance);

// The options for canonicalizing an image that is already on the canvas of `spec` (see above).
OrbitSpec turned_spec(const OrbitSpec& spec);

// The spec of the orbit the turned copies g . I are drawn from (see above).
OrbitSpec input_orbit_spec(const OrbitSpec& spec);

// True when every element of the orbit of an `input`-sized image is a grid permutation.
bool orbit_exact(const OrbitSpec& spec, cv::Size input);

// "3 (270 deg)", "5 (mirror, then 90 deg)": an element for reports.
std::string describe_element(const Group& group, int index);

}  // namespace eq::check
