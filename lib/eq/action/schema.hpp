#pragma once
// Action schemas: which fields of a JSON action are geometric, and how each transforms
// (conventions section 5).
//
// An action is any JSON document a policy prints. A schema lists fields by JSON Pointer
// (RFC 6901) with "*" matching every element of an array (or member of an object), so that a
// list of points or a chunk of steps is one line of schema. Fields the schema does not name pass
// through untouched. Schema JSON:
//   {"fields": [
//      {"path": "/pick", "type": "pixel_point"},                      // [x, y] pixels
//      {"path": "/place", "type": "pixel_point", "order": "yx"},     // [row, col] pixels
//      {"path": "/push", "type": "pixel_vector"},
//      {"path": "/angle", "type": "planar_angle", "units": "deg", "sense": "ccw"},
//      {"path": "/steps/*/xy", "type": "pixel_point"},
//      {"path": "/flat", "type": "pixel_point", "slice": [0, 2]},    // components 0..1 of an array
//      {"path": "/gripper", "type": "invariant"}]}
// Types: pixel_point, pixel_vector, planar_angle, invariant (world-frame and 3-D types extend
// this list; they carry their own attributes, e.g. a calibration).
// A planar angle is radians by default, positive = CCW as displayed ("sense": "cw" flips it);
// "period" (default 2 pi, or 360 in degrees) is the angle's symmetry, used by distances; an
// optional "wrap": [lo, hi] wraps mapped values into [lo, hi).
//
// Mapping: a pixel point p becomes map(p), a vector v becomes linear(map) v, an angle follows
// the direction it points in (mirrors reverse it). `map` is a TransformRecord's from_canonical
// (canonical -> original, eq-uncanon) or to_canonical (original -> canonical, --inverse), or an
// orbit element's to_element (eq-check).

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "eq/transform.hpp"

namespace eq::action {

// How far apart two values of one field are, in the field's own unit.
struct FieldDistance {
  std::string path;  // the concrete pointer, wildcards expanded ("/steps/3/xy")
  std::string type;  // "pixel_point", ...
  std::string unit;  // "px", "rad", "deg", "" (invariant: 0 when equal, else 1 or |a - b|)
  double distance = 0.0;
};

class Schema {
 public:
  // Parses a schema document; throws eq::Error naming the bad field and value.
  static Schema from_json(const nlohmann::json& schema);
  // Parses a schema argument: inline JSON (starting with '{') or a file path.
  static Schema from_argument(const std::string& argument);
  // Parses --field shorthands "POINTER=TYPE[,key=value...]", e.g. "/angle=planar_angle,units=deg".
  static Schema from_shorthands(const std::vector<std::string>& fields);

  // Adds the fields of `other` after this schema's.
  void append(const Schema& other);
  bool empty() const;

  // The action with every named field mapped through `map`. Throws eq::Error naming the pointer
  // when a named field is missing or has the wrong shape.
  nlohmann::json apply(const nlohmann::json& action, const Affine2& map) const;

  // Per-field distances between two actions of this schema (for eq-check).
  std::vector<FieldDistance> compare(const nlohmann::json& a, const nlohmann::json& b) const;

  nlohmann::json to_json() const;

  struct Field;  // defined in schema.cpp

 private:
  std::vector<nlohmann::json> m_fields;  // validated field descriptions
};

}  // namespace eq::action
