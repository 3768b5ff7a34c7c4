#pragma once
// The values of the batch options of eq-canon and eq-score (man eq(7), RECORD STREAMS;
// eq-canon(1)), declared and validated by app/shared_options.hpp:
//
//   -j, --jobs N             worker threads (default 1; 0 = one per core)
//       --records [FILE]     the input is a record stream (JSON Lines), not a frame stream
//       --image-field F      a record field holding an image path (repeatable; default /image)
//       --root DIR           relative image paths are taken against DIR (default: the record
//                            file's folder, or the current folder for standard input)
//       --keep-going         report a bad record and carry on; exit 2 at the end
//       --total N            the number of frames to expect, for the progress line's ETA
// eq-canon only (its record mode writes images):
//   -O, --out-dir DIR        write the canonical images under DIR, same relative names
//       --overwrite          replace existing output files
//       --resume             skip records whose outputs a previous run finished
//       --fsync              flush each output file to disk before renaming it into place
//   -s, --schema SCHEMA      bring the record's action into the canonical frame
//   -f, --field SPEC         the same as a field shorthand (repeatable)

#include <string>
#include <vector>

namespace eq::app {

struct BatchOptions {
  int jobs = 1;
  bool records = false;
  std::string records_path;  // --records FILE, or empty (the stream is the positional input)
  std::vector<std::string> image_fields;
  std::string root;
  bool keep_going = false;
  long total = 0;
  // eq-canon's record mode
  std::string out_dir;
  bool overwrite = false;
  bool resume = false;
  bool fsync = false;
  std::string schema;
  std::vector<std::string> fields;
};

}  // namespace eq::app
