// eq-score: the score of every orbit element of each frame, and the element a canonicalizer
// would choose, as one transform record per frame (JSON Lines on stdout). With --records, the
// input is a record stream naming images, and each record comes out with its transform added.
// The work is lib/eq/app/score.hpp's.
#include "eq/app/score.hpp"

int main(int argc, char** argv) {
  return eq::app::score_main(argc, argv);
}
