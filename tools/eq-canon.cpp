// eq-canon: the canonical pose of each frame, and the transform record that undoes it.
//
// Reads a frame stream, takes the orbit of each frame under the group, scores every element
// (a built-in scorer, or scores another program computed), and writes the best element, the
// canonical image, on stdout; the transform records go to -t FILE, one JSON line per frame.
// With --apply, frames are turned by given records instead. With --records, the input is a
// record stream naming images: the canonical images go under -O DIR and the records, each
// with its transform, to stdout. The work is lib/eq/app/canon.hpp's.
#include "eq/app/canon.hpp"

int main(int argc, char** argv) {
  return eq::app::canon_main(argc, argv);
}
