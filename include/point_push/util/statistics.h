// Small order statistics shared by the estimators (header-only: every core library may use it).
#pragma once

#include <algorithm>
#include <limits>
#include <vector>

namespace point_push {

/// The median of `v` (the mean of the two middle values for an even count); NaN when empty.
inline double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + m, v.end());
  if (v.size() % 2) return v[m];
  return 0.5 * (v[m] + *std::max_element(v.begin(), v.begin() + m));
}

}  // namespace point_push
