#pragma once
// eq-uncanon's work: map a policy's actions between the canonical and the original frame.
//
// Each action (one JSON document, or JSON Lines; document_reader.hpp) is mapped with the
// transform record of the same position (transform_list.hpp) through its from_canonical
// (canonical -> original) or, with `inverse`, its to_canonical (original -> canonical: turning
// demonstrations into training data), and written as one compact JSON line. The schema is a
// preset's (presets.hpp), a schema file's and the -f shorthands', in that order. The schema,
// the bounds, the heightmap and the map folder are read and checked before the first action is
// read, so bad options produce no output; an error at action n leaves the n - 1 whole lines
// before it.
//
// Added output members (only for actions that are JSON objects):
//   "eq_out_of_bounds": [{"path": "/actions/3/1", "value": 1.02}, ...]  a re-normalised
//       component outside [-1, 1], not clipped; also one stderr line per such action;
//   "eq_approximate": true  the calibration says the world map is an approximation (a
//       perspective camera); a warning on stderr once per run says why.

#include <cstdio>
#include <string>
#include <vector>

#include "eq/action/schema.hpp"

namespace eq::action {

// The options of the world-frame and preset layer (declared by app/shared_options.hpp).
struct WorldOptions {
  std::string preset;      // --preset NAME
  std::string bounds;      // --bounds FILE: q01/q99 statistics for the normalisation
  std::string bounds_key;  // --bounds-key KEY: the data set in FILE
  std::string heightmap;   // --heightmap FILE: of the destination frame, 1 channel
  std::string map_dir;     // --map-dir DIR: where turned map files are written
};

struct UncanonOptions {
  std::string transform;            // -t: a record file, or JSON Lines of records
  std::string schema;               // -s: a schema file or inline JSON; empty = none
  std::vector<std::string> fields;  // -f: field shorthands, appended to the schema's fields
  bool inverse = false;             // --inverse
  std::string input = "-";          // ACTION: a file, "-" = stdin
  WorldOptions world;
};

// The schema the options give: the preset's, the schema file's and the -f shorthands', in that
// order, with the bounds set from --bounds. Throws eq::UsageError when it has no field, when its
// world fields lack a calibration or its normalisation its bounds, or for bounds nobody asked
// for; eq::Error for a bad schema or bounds file. (eq-uncanon and eq-serve read it alike.)
Schema read_schema(const UncanonOptions& options);

// Throws eq::UsageError for options that cannot work together (no fields; transform and
// actions both on stdin; bounds nobody asked for) and eq::Error for bad input; lines already
// written are whole.
void uncanon(const UncanonOptions& options, std::FILE* out = stdout);

}  // namespace eq::action
