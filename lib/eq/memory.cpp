#include "eq/memory.hpp"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace eq {

void keep_freed_memory() {
#if defined(__GLIBC__)
  constexpr int kMmapThreshold = 32 << 20;   // blocks larger than this are still mapped
  constexpr int kTrimThreshold = 256 << 20;  // free memory kept at the top of the heap
  mallopt(M_MMAP_THRESHOLD, kMmapThreshold);
  mallopt(M_TRIM_THRESHOLD, kTrimThreshold);
#endif
}

}  // namespace eq
