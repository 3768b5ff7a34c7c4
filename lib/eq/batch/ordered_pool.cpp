#include "eq/batch/ordered_pool.hpp"

#include "eq/error.hpp"

namespace eq::batch {

int worker_count(int requested) {
  if (requested < 0)
    throw UsageError("-j must be a number of threads >= 0, not " + std::to_string(requested));
  if (requested == 0) {
    const unsigned cores = std::thread::hardware_concurrency();
    return cores == 0 ? 1 : static_cast<int>(cores);
  }
  return requested;
}

}  // namespace eq::batch
