// Small statistics of samples, shared by the importers and the reports.
#pragma once
#include <algorithm>
#include <vector>

namespace arvo {

/// The middle value of an odd count, the mean of the two middle ones of an even count; 0 when
/// there are none.
inline double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace arvo
