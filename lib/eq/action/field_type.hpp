#pragma once
// Field types: how one kind of action value transforms (conventions section 5), and the
// registry of all of them.
//
// The registry is a table of FieldTypeInfo entries {name, summary, attributes, parse}. `parse`
// reads a field's type-specific attributes (units, order, a calibration, ...) and returns a
// FieldType, whose apply() maps one value and whose distance() measures how far apart two values
// are. The schema does everything else: pointers, wildcards, slices, pass-through of unnamed
// fields. A new type (world_point, yaw, quaternion, ...) is one new entry with its own
// attributes; neither the schema nor the tools change.
//
// A value is what a field's pointer names, after the field's "slice" (if any) picked
// components of an array: a slice of one component is that number, a wider slice the array of
// its components. A type that reads k numbers (components() == k) gets [c0, ..., c(k-1)] for
// k > 1 and a bare number for k == 1; a type with components() == 0 takes any JSON value.
// Mapped numbers are written as JSON floats (an integer pixel becomes a float).

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "eq/action/attributes.hpp"
#include "eq/action/frame_map.hpp"
#include "eq/action/json.hpp"
#include "eq/action/unit.hpp"

namespace eq::action {

// How two values are compared (FieldType::measure): on an exact orbit every element permutes
// pixels, so maps must match pixel for pixel; on an interpolated one a map's value may come
// from a pixel's 3x3 neighbourhood.
// `coverage` (when given, and of a map's size) marks with non-zero the pixels where both maps
// show their frames' content, not the fill a warp put where the source did not reach; maps
// are compared there only (map_coverage in map_field.hpp).
struct Comparison {
  explicit Comparison(bool exact_ = true, const cv::Mat* coverage_ = nullptr,
                      std::string map_root_ = {})
      : exact(exact_), coverage(coverage_), map_root(std::move(map_root_)) {}

  bool exact;
  const cv::Mat* coverage;  // CV_8U, or none
  std::string map_root;     // the folder of relative map file paths; empty: the current folder
};

// One distance between two values of a field: `part` is empty for types measured by one
// number, else the part ("position", "orientation" of a pose), each in its own unit.
struct Measure {
  std::string part;
  Unit unit = Unit::none;
  double distance = 0.0;
};

class FieldType {
 public:
  virtual ~FieldType() = default;

  // How many numbers one value holds (a slice must span exactly this many); 0 = any value.
  virtual int components() const = 0;
  // The unit of distance() (unit.hpp).
  virtual Unit unit() const = 0;
  // The value mapped through `map`. `where` names the value for messages ("/pick",
  // "/flat[0:2]"). Throws eq::Error "WHERE must be [x, y] numbers, not ..." for a value of the
  // wrong shape.
  virtual Json apply(const Json& value, const FrameMap& map, const std::string& where) const = 0;
  // How far apart two values of this field are, in unit(); throws like apply().
  virtual double distance(const Json& a, const Json& b, const std::string& where) const = 0;
  // The distances an audit judges, each in its unit: by default one, distance() in unit().
  // A pose measures its position (world) and orientation (radian) apart; a map measures as
  // unit.hpp says for `how`.
  virtual std::vector<Measure> measure(const Json& a, const Json& b, const std::string& where,
                                       const Comparison& how) const;
  // True when apply() needs the frames' pixel-to-world calibration (FrameMap::world).
  virtual bool needs_world() const { return false; }
  // Writes the type's own attributes, defaults filled in, into a field description.
  virtual void describe(Json& field) const = 0;
};

struct FieldTypeInfo {
  std::string name;                     // "pixel_point"
  std::string summary;                  // one line, for --help and the manual
  std::vector<std::string> attributes;  // the type's own attribute names
  // Reads the type's attributes; throws eq::Error naming attributes.where().
  std::shared_ptr<const FieldType> (*parse)(Attributes& attributes);
};

// Every field type, in the order help texts list them.
const std::vector<FieldTypeInfo>& field_types();
std::vector<std::string> field_type_names();
// The entry named `name`; throws eq::Error "WHERE: unknown field type ... (did you mean ...?)".
const FieldTypeInfo& find_field_type(const std::string& name, const std::string& where);

// Reads a value of `count` finite numbers (a bare number when count == 1) and returns them;
// throws eq::Error "WHERE must be SHAPE, not VALUE". For the types' apply() and distance().
std::vector<double> read_numbers(const Json& value, std::size_t count, const std::string& where,
                                 const std::string& shape);
// A number as a JSON float, -0.0 written as 0.0.
Json float_json(double value);

}  // namespace eq::action
