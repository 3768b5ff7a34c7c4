// eq-orbit: the orbit of each frame under a group, as a frame stream (|G| frames per input
// frame, in element order) or as files in a folder, with an index of transform records.
// The work is lib/eq/app/orbit.hpp's.
#include "eq/app/orbit.hpp"

int main(int argc, char** argv) {
  return eq::app::orbit_main(argc, argv);
}
