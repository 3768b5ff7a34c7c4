#pragma once
// eq-orbit (eq-orbit(1)): the orbit of each frame under a group, as a frame stream (|G| frames
// per input frame, in element order) or as files in a folder, with an index of transform
// records.
//
// Stream mode: the elements on `out`, and with `index_path` one transform record per element
// ("frame" added, 1-based), each written before its element, committed at the end. Folder mode
// (`out_dir`): element i of frame n as DIR/orbit-n-i.FORMAT, and the index on `out`, each
// record with "path" (the file's name in DIR) added. An existing file in DIR is replaced; without
// `overwrite` that is said once on stderr (a later version will refuse, as eq-canon -O does).

#include <cstdio>
#include <string>

#include "eq/tool_options.hpp"

namespace eq::app {

struct OrbitToolOptions {
  OrbitOptions orbit;
  OutputOptions output;
  std::string index_path;  // --index FILE, or empty
  std::string out_dir;     // -O DIR, or empty: a frame stream on `out`
  bool overwrite = false;  // --overwrite
  std::string input = "-";

  // Throws eq::UsageError for a combination that cannot work (--index -, --index with -O).
  void validate() const;
};

// Runs eq-orbit; returns the exit status. Throws eq::Error for bad input.
int run_orbit(const OrbitToolOptions& options, std::FILE* out = stdout);

// The eq-orbit command: parses argv and runs (app/run_tool.hpp).
int orbit_main(int argc, char** argv);

}  // namespace eq::app
