// eq-dataset: canonicalize demonstration datasets in their own formats, file by file.
//
// One subcommand per format (eq-dataset(1)): `rlds` for RLDS episodes in TFRecord shards,
// `hdf5` for LIBERO and robomimic HDF5 files. Each input file becomes a file of the same name
// and layout under -O DIR, its images canonical and its action fields in the canonical frame,
// with its transform records beside it. The work is lib/eq/app/dataset.hpp's and
// lib/eq/dataset/'s.
#include "eq/app/dataset.hpp"

int main(int argc, char** argv) {
  return eq::app::dataset_main(argc, argv);
}
