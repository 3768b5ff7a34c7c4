#pragma once
// Normalised action components (conventions section 5; OpenVLA-OFT's q01/q99 bounds, Diffusion
// Policy's min/max): un-normalised before the fields are mapped, re-normalised after.
//
// Schema JSON (the "normalization" member of a schema, a list):
//   {"path": "/actions/*",          // every array of numbers it names is one normalised vector
//    "low": [...], "high": [...],   // per component (q01 and q99), or
//    "file": "stats.json",          // a statistics file (below), relative to the schema's folder
//    "key": "libero_spatial_no_noops", // which data set of the file (optional when it has one)
//    "mask": [true, ..., false],    // which components are normalised (default all)
//    "epsilon": 1e-8}               // OpenVLA-OFT's guard against q99 == q01 (default 0)
// With none of low/high/file the bounds come from the command line (eq-uncanon --bounds).
// A statistics file is OpenVLA-OFT's dataset_statistics.json {KEY: {"action": {"q01": [...],
// "q99": [...], "mask": [...]}}}, or one data set's {"action": {...}}, or {"q01", "q99"[,
// "mask"]} itself ("low"/"high" and "min"/"max" are read as well).
//
// For a normalised value n of a masked component with bounds lo, hi (OFT's formulas):
//   un-normalise  a = (n + 1) / 2 (hi - lo + epsilon) + lo
//   re-normalise  n = 2 (a - lo) / (hi - lo + epsilon) - 1
// A re-normalised value outside [-1, 1] (by more than 1e-9) is written as it is, never clipped,
// and reported (OutOfBounds): a turn of a box of bounds is not inside the box.

#include <optional>
#include <string>
#include <vector>

#include "eq/action/json.hpp"
#include "eq/action/pointer.hpp"

namespace eq::action {

struct Bounds {
  std::vector<double> low;
  std::vector<double> high;
  std::vector<bool> mask;  // empty = every component
};

struct OutOfBounds {
  std::string path;    // "/actions/3/1": the vector's pointer and the component
  double value = 0.0;  // the re-normalised value, outside [-1, 1]
};

// Reads a statistics file (see above); throws eq::Error naming the file and what is missing,
// and, for a file of several data sets without `key`, listing them.
Bounds read_bounds_file(const std::string& path, const std::string& key);

class Normalization {
 public:
  // Parses one entry; relative file names are taken against `folder` (empty: the current one).
  static Normalization from_json(const Json& entry, const std::string& where,
                                 const std::string& folder);

  // True when the bounds are to come from the command line.
  bool needs_bounds() const { return !m_bounds; }
  void set_bounds(Bounds bounds, const std::string& source);

  // Un-normalises every vector the pointer names, in place. Throws eq::Error naming the
  // vector when it is not an array of numbers of the bounds' length.
  void unnormalize(Json& action) const;
  // Re-normalises in place and appends the components that left [-1, 1].
  void normalize(Json& action, std::vector<OutOfBounds>& out_of_bounds) const;

  Json to_json() const;

 private:
  void check(const Json& vector, const Pointer& at) const;

  Pointer m_pointer;
  std::optional<Bounds> m_bounds;
  std::vector<bool> m_mask;
  double m_epsilon = 0.0;
  std::string m_where;
};

}  // namespace eq::action
