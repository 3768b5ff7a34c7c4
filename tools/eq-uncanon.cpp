// eq-uncanon: map a policy's actions from the canonical frame back to the original frame
// (or, with --inverse, demonstrations from the original frame into the canonical one).
// The work is lib/eq/app/uncanon.hpp's.
#include "eq/app/uncanon.hpp"

int main(int argc, char** argv) {
  return eq::app::uncanon_main(argc, argv);
}
