#include "eq/check/margins.hpp"

#include <limits>

#include "eq/check/statistics.hpp"

namespace eq::check {

MarginDistribution margin_distribution(const std::vector<double>& margins, double tie_tolerance) {
  MarginDistribution out;
  out.count = static_cast<long>(margins.size());
  out.tie_tolerance = tie_tolerance;
  for (int q : {0, 5, 25, 50, 75, 95, 100})
    out.quantiles.emplace_back(q, percentile(margins, q));

  out.bins.push_back({0.0, tie_tolerance, 0});
  for (double edge : {1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1, 1.0}) {
    if (edge > tie_tolerance)
      out.bins.push_back({out.bins.back().high, edge, 0});
  }
  out.bins.push_back({out.bins.back().high, std::numeric_limits<double>::infinity(), 0});
  for (double m : margins) {
    for (MarginBin& bin : out.bins) {
      if (m <= bin.high) {
        ++bin.count;
        break;
      }
    }
  }
  return out;
}

}  // namespace eq::check
