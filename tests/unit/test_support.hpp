#pragma once
// Shared helpers of the unit tests: where the sources and the Debian test images are.

#include <string>

namespace eq::test {

std::string source_dir();
// The sample photographs of Debian's python3-skimage (astronaut.png, chelsea.png, ...).
std::string skimage_data_dir();
bool have_skimage();

}  // namespace eq::test
