#pragma once
// Action schemas: which fields of a JSON action are geometric, and how each transforms
// (conventions section 5).
//
// An action is any JSON document a policy prints. A schema lists fields by JSON Pointer
// (RFC 6901, pointer.hpp) with "*" matching every element of an array (or member of an object),
// so that a list of points or a chunk of steps is one line of schema. Fields the schema does not
// name pass through untouched, in their order (the action layer uses nlohmann::ordered_json,
// json.hpp). Schema JSON:
//   {"fields": [
//      {"path": "/pick", "type": "pixel_point"},                      // [x, y] pixels
//      {"path": "/place", "type": "pixel_point", "order": "yx"},     // [row, col] pixels
//      {"path": "/push", "type": "pixel_vector"},
//      {"path": "/angle", "type": "planar_angle", "units": "deg", "sense": "ccw"},
//      {"path": "/steps/*/xy", "type": "pixel_point"},
//      {"path": "/flat", "type": "pixel_point", "slice": [0, 2]},    // components 0 and 1
//      {"path": "/flat", "type": "planar_angle", "slice": [2, 3]},   // component 2
//      {"path": "/gripper", "type": "invariant"}],
//    "name": "...", "description": "...",                             // optional
//    "calibration": {...},        // pixel-to-world maps for world types (calibration.hpp)
//    "normalization": [{...}]}    // normalised components (normalization.hpp)
// The types and their attributes are the registry's (field_type.hpp): pixel_point,
// pixel_vector (pixel.hpp), planar_angle (planar_angle.hpp), world_point, world_vector, yaw
// (world.hpp), quaternion, axis_angle, euler, rotation_matrix, pose (orientation.hpp), map
// (map_field.hpp), invariant (invariant.hpp).
//
// Order of work in apply(): the normalised vectors are un-normalised, every field is mapped
// (each read from the un-normalised action), then the vectors are re-normalised; components
// that leave [-1, 1] are reported in the ApplyReport, not clipped.
// "slice": [begin, end] selects components begin..end-1 of a numeric array; it must span as
// many components as the type reads. "optional": true lets a field be absent from an action
// (a preset naming fields some policies print and others do not); by default a field that
// names nothing is an error. Two fields may not name the same value (or one value
// inside another) in an action: that would map it twice.
//
// Mapping: `map` is a TransformRecord's from_canonical (canonical -> original, eq-uncanon) or
// to_canonical (original -> canonical, --inverse), or an orbit element's to_element (eq-check).

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "eq/action/calibration.hpp"
#include "eq/action/field_type.hpp"
#include "eq/action/frame_map.hpp"
#include "eq/action/json.hpp"
#include "eq/action/normalization.hpp"
#include "eq/action/pointer.hpp"

namespace eq::action {

// How far apart two values of one field are, in the field's own unit.
struct FieldDistance {
  std::string path;  // the concrete pointer, wildcards expanded ("/steps/3/xy"), plus
                     // "[begin:end]" when the field has a slice ("/flat[0:2]")
  std::string part;  // empty, or the part of a value measured in parts ("position" of a pose)
  std::string type;  // "pixel_point", ...
  Unit unit = Unit::none;
  double distance = 0.0;

  // The path, with the part when there is one: "/action[0:7] (position)".
  std::string label() const { return part.empty() ? path : path + " (" + part + ")"; }
};

// What apply() found besides the mapped action.
struct ApplyReport {
  std::vector<OutOfBounds> out_of_bounds;
};

class Schema {
 public:
  struct Slice {
    std::size_t begin = 0;
    std::size_t end = 0;
  };
  struct Field {
    Pointer pointer;
    std::optional<Slice> slice;
    std::string type;  // the registry name
    std::shared_ptr<const FieldType> behaviour;
    bool optional = false;

    // How messages and distances name the value at `concrete`: "/flat[0:2]".
    std::string label(const Pointer& concrete) const;
  };

  // Parses a schema document; throws eq::Error naming `source`, the field and the bad value.
  // Relative file names in it (normalization files) are taken against `folder`.
  static Schema from_json(const Json& schema, const std::string& source = "the schema",
                          const std::string& folder = "");
  // Parses a schema argument: inline JSON (starting with '{') or a file path.
  static Schema from_argument(const std::string& argument);
  // Parses field shorthands "POINTER=TYPE[,key=value...]" (shorthand.hpp).
  static Schema from_shorthands(const std::vector<std::string>& shorthands);

  // Adds the fields and normalisations of `other` after this schema's, and its calibration;
  // throws eq::Error when both have a calibration.
  void append(const Schema& other);
  bool empty() const { return m_fields.empty(); }
  const std::vector<Field>& fields() const { return m_fields; }

  // The action with every named field mapped through `map`; everything else is copied as it
  // is. Throws eq::Error naming the pointer when a named field is missing or has the wrong
  // shape, or when two fields name the same value.
  Json apply(const Json& action, const FrameMap& map) const;
  Json apply(const Json& action, const FrameMap& map, ApplyReport& report) const;

  // The calibration, or null when the schema has none.
  const Calibration* calibration() const { return m_calibration ? &*m_calibration : nullptr; }
  // True when a normalisation waits for bounds from the command line; set_bounds() gives them.
  bool needs_bounds() const;
  // True when the schema has a normalisation (its values are normalised, not in env units).
  bool normalizes() const { return !m_normalizations.empty(); }
  // True when a field needs the pixel-to-world calibration.
  bool needs_world() const;
  void set_bounds(const Bounds& bounds, const std::string& source);

  // Per-field distances between two actions of this schema (for eq-check), one entry per
  // concrete value (and part, FieldType::measure) in a's order; `a` is the action found, `b` the
  // one expected (a map's distance is relative to b's range). Throws eq::Error like apply(),
  // naming "the first action" or "the second action".
  std::vector<FieldDistance> compare(const Json& a, const Json& b,
                                     const Comparison& how = Comparison()) const;

  // The schema as from_json() reads it, every attribute written out.
  Json to_json() const;

 private:
  std::vector<Field> m_fields;
  std::optional<Calibration> m_calibration;
  std::vector<Normalization> m_normalizations;
};

}  // namespace eq::action
