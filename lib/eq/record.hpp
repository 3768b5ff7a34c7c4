#pragma once
// The transform record (conventions section 3): what eq-canon chose and how to map points.
//
// One JSON object per frame. `to_canonical` maps input pixels to canonical pixels and
// `from_canonical` is its inverse; every point, vector and angle is mapped through these two
// matrices, never through re-derived geometry. `element` is i* (I_c = g_i* . I) and `g_est` is
// its inverse (I = g_est . I_c): canonical-frame actions map back with g_est, demonstration
// actions map into the canonical frame with g_est^-1.
//
// JSON form (written with keys in alphabetical order; unknown keys read from a record are kept
// in `extra` and written back unchanged):
//   {"group":"C4","element":1,"g_est":3,"angle":1.5707963267948966,"angle_deg":90.0,
//    "mirror":false,"input_size":[W,H],"canonical_size":[S,S],"canvas":"square","fill":0,
//    "interpolation":"bilinear","disk_mask":false,"exact":true,
//    "to_canonical":[[a,b,c],[d,e,f]],"from_canonical":[[...],[...]],
//    "scorer":"moments","scores":[...],"margin":0.25,"ambiguous":false,"tie_tolerance":1e-6}
// `margin` is null for a group of one element. With a translation canonicalizer the record also
// holds "translation" (its mode) and "shift" ([dx, dy], the integer shift added to the canvas
// offset; to_canonical includes it). A record without them has no shift.

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "eq/orbit.hpp"
#include "eq/transform.hpp"

namespace eq {

struct TransformRecord {
  OrbitSpec spec;
  int element = 0;
  cv::Size input_size;
  cv::Size canonical_size;
  bool exact = true;
  Affine2 to_canonical;
  Affine2 from_canonical;
  std::string scorer;
  std::vector<double> scores;
  std::optional<double> margin;  // none for a one-element group
  bool ambiguous = false;
  double tie_tolerance = 0.0;
  cv::Point shift;  // the translation canonicalizer's shift on the canvas (translation.hpp)
  nlohmann::json extra = nlohmann::json::object();  // unknown fields, passed through

  int g_est() const { return spec.group.inverse(element); }
};

// The record of element `element` of `spec` for an input placed on `canvas`, with no scores.
TransformRecord make_record(const OrbitSpec& spec, const Canvas& canvas, int element);
// The same for an input of `input` pixels placed without a shift.
TransformRecord make_record(const OrbitSpec& spec, cv::Size input, int element);

nlohmann::json to_json(const TransformRecord& record);

// Reads and validates a record: every required key present with the right type, the element in
// the group, and from_canonical the inverse of to_canonical. Throws eq::Error naming the key.
TransformRecord record_from_json(const nlohmann::json& json);

// Parses one JSON document from text; throws eq::Error naming `source` and the position.
nlohmann::json parse_json(const std::string& text, const std::string& source);

// Reads the file (or "-" for stdin) whole and parses one record from it.
TransformRecord read_record_file(const std::string& path);

// The canvas the record's input was placed on: the canvas policy's, moved by the shift.
Canvas record_canvas(const TransformRecord& record);

// Throws eq::Error unless `record` was made for an input of `size` pixels.
void check_fits(const TransformRecord& record, cv::Size size, const std::string& what);

}  // namespace eq
