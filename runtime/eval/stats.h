// Summary statistics of a set of non-negative errors, with the definitions evo and the TUM benchmark tools use,
// so numbers compare one to one: population std (divide by n, numpy's default) and the median of an even count
// as the mean of the two middle values.
#pragma once

#include <cstddef>
#include <span>

namespace attslam::eval {

struct ErrorStats {
  double rmse = 0;    // sqrt(sse / n)
  double mean = 0;    // sum e_i / n
  double median = 0;  // middle value; mean of the two middle values when n is even
  double std = 0;     // sqrt(sum (e_i - mean)^2 / n)
  double min = 0;
  double max = 0;
  double sse = 0;  // sum e_i^2
  std::size_t count = 0;
};

// All fields zero for an empty span (count 0 says there was nothing); callers that need data check first.
ErrorStats ComputeStats(std::span<const double> errors);

}  // namespace attslam::eval
