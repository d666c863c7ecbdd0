#pragma once
// Summary statistics of the evaluations (`deixis eval point`, `deixis eval loo`).
#include <cstddef>
#include <vector>

namespace dx::ops {

struct Summary {
  double median = 0.0;
  double p99 = 0.0;
  double mean = 0.0;
  double max = 0.0;
  size_t count = 0;
};
// Median and p99 by linear interpolation between order statistics; empty input gives zeros.
Summary summarize(std::vector<double> values);

}  // namespace dx::ops
