// eq-fit: fit the fitted scorer from images assumed upright and write its model file, for
// eq-score, eq-canon and eq-check -m fitted:MODEL. The work is lib/eq/app/fit.hpp's.
#include "eq/app/fit.hpp"

int main(int argc, char** argv) {
  return eq::app::fit_main(argc, argv);
}
