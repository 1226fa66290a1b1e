// Sample summaries; see statistics.h.
#include "core/statistics.h"

#include <algorithm>

#include "core/error.h"

namespace codedvo {

double Median(std::vector<double> values) {
  Ensure(!values.empty(), "median of no values");
  const size_t n = values.size();
  std::sort(values.begin(), values.end());
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

}  // namespace codedvo
