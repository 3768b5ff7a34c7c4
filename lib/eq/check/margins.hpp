#pragma once
// The distribution of canonicalization margins over an audit: how close the scorer came to a
// tie (conventions section 3: margin = best score minus the runner-up's).
//
// A margin within the tie tolerance makes a record ambiguous; small margins above it are the
// near-symmetric inputs, where a little noise (or an interpolated rotation) can change the
// choice. The distribution is given as quantiles (numpy's linear interpolation, statistics.hpp)
// and as a histogram over decades, which suits scores of any scale: the first bin holds the
// ambiguous margins (<= tie tolerance), then (tie, 1e-6], (1e-6, 1e-5], ..., (0.1, 1], (1, inf),
// bins whose upper edge is not above the tie tolerance left out. Margins are finite and >= 0.

#include <string>
#include <vector>

namespace eq::check {

struct MarginBin {
  double low = 0.0;   // exclusive (inclusive 0 for the first bin)
  double high = 0.0;  // inclusive; +inf for the last bin
  long count = 0;
};

struct MarginDistribution {
  long count = 0;
  double tie_tolerance = 0.0;
  // The 0th, 5th, 25th, 50th, 75th, 95th and 100th percentiles (NaN when count is 0).
  std::vector<std::pair<int, double>> quantiles;
  std::vector<MarginBin> bins;  // see above; their counts add up to `count`
};

MarginDistribution margin_distribution(const std::vector<double>& margins, double tie_tolerance);

}  // namespace eq::check
