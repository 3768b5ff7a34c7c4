// Shared helpers of the unit tests (see test_support.hpp).
#include "test_support.hpp"

#include <cstdlib>
#include <filesystem>

namespace eq::test {

std::string source_dir() { return EQ_SOURCE_DIR; }

std::string skimage_data_dir() { return "/usr/lib/python3/dist-packages/skimage/data"; }

bool have_skimage() { return std::filesystem::exists(skimage_data_dir() + "/astronaut.png"); }

}  // namespace eq::test
