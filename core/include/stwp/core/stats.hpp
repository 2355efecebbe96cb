#pragma once
// Small summary statistics used by reports and benchmarks.
#include <vector>

namespace stwp {

struct Summary {
  int count = 0;
  double mean = 0, min = 0, max = 0, p50 = 0, p95 = 0;
};

/// Percentile by linear interpolation between closest ranks; q in [0, 1]. Empty -> 0.
double Percentile(std::vector<double> values, double q);
Summary Summarize(const std::vector<double>& values);

}  // namespace stwp
