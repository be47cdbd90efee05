#pragma once
// Count, mean, sample standard deviation (divisor n - 1), minimum and maximum of a stream of
// numbers, by Welford's update, which keeps its accuracy when the spread is small against the mean
// (sample-to-sample fluctuations of q/P near 0.3 are of order 1e-3).
#include <algorithm>
#include <cmath>
#include <limits>

namespace staircase::study {

class RunningStatistics {
 public:
  void add(double x) {
    ++count_;
    const double delta = x - mean_;
    mean_ += delta / static_cast<double>(count_);
    m2_ += delta * (x - mean_);
    min_ = std::min(min_, x);
    max_ = std::max(max_, x);
  }
  long long count() const { return count_; }
  // NaN without values.
  double mean() const { return count_ > 0 ? mean_ : std::numeric_limits<double>::quiet_NaN(); }
  // Sample standard deviation, sqrt(sum (x - mean)^2 / (n - 1)); NaN for fewer than two values.
  double standard_deviation() const {
    return count_ > 1 ? std::sqrt(m2_ / static_cast<double>(count_ - 1)) : std::numeric_limits<double>::quiet_NaN();
  }
  double min() const { return count_ > 0 ? min_ : std::numeric_limits<double>::quiet_NaN(); }
  double max() const { return count_ > 0 ? max_ : std::numeric_limits<double>::quiet_NaN(); }

 private:
  long long count_ = 0;
  double mean_ = 0.0;
  double m2_ = 0.0;
  double min_ = std::numeric_limits<double>::infinity();
  double max_ = -std::numeric_limits<double>::infinity();
};

}  // namespace staircase::study
