// The median of a benchmark's samples: this VM's timings have spikes that a mean would carry.
#pragma once

#include <algorithm>
#include <vector>

namespace mjbench::bench {

// 0 for no samples; the mean of the two middle samples for an even count.
inline double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  if (n == 0) return 0.0;
  return n % 2 == 1 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

}  // namespace mjbench::bench
