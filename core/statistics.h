// Small summaries of samples that several stages report: the median of trials (the CodedVO paper
// reports the median ATE of five runs, Shah et al., RA-L 2024, Sec. IV) and of step times.
#pragma once

#include <vector>

namespace codedvo {

// The median of values: the middle one, or the mean of the middle two for an even count.
// Throws codedvo::Error when values is empty.
double Median(std::vector<double> values);

}  // namespace codedvo
