#pragma once
// Contiguous ranges of work units (blocks of pairs, grains), one per thread of a team, that stay
// with the same thread from one step to the next, so that a thread finds the pair histories and
// scratch it wrote last step in its own cache (a dynamic schedule hands a block to either thread
// and made the resolve pass about a third slower per pair on 2 threads). The boundaries follow the
// measured times: after each pass they move toward equal times, which absorbs both uneven work and
// a thread slowed down by another process on its core. Which thread does a unit never changes a
// result (the caller's sums run in a fixed order).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace staircase::dynamics {

class BalancedRanges {
 public:
  // Ranges for `team` threads over `units` units: kept if both are unchanged since the last call,
  // else cut at equal shares of the weight, `cumulative(u)` being the weight of units [0, u).
  template <class Cumulative>
  void prepare(int team, std::size_t units, Cumulative cumulative) {
    const auto threads = static_cast<std::size_t>(std::max(team, 1));
    if (bounds_.size() == threads + 1 && bounds_.back() == units) return;
    bounds_.assign(threads + 1, units);
    seconds_.assign(threads, 0.0);
    bounds_[0] = 0;
    const double total = cumulative(units);
    std::size_t u = 0;
    for (std::size_t t = 1; t < threads; ++t) {
      const double target = total * static_cast<double>(t) / static_cast<double>(threads);
      while (u < units && cumulative(u) < target) ++u;
      bounds_[t] = u;
    }
  }
  std::size_t begin(int t) const { return bounds_[static_cast<std::size_t>(t)]; }
  std::size_t end(int t) const { return bounds_[static_cast<std::size_t>(t) + 1]; }
  int threads() const { return static_cast<int>(seconds_.size()); }
  // Thread t's time for its range in this pass (each thread writes its own entry).
  void record(int t, double seconds) { seconds_[static_cast<std::size_t>(t)] = seconds; }

  // One thread, after every thread recorded: moves each boundary half way to where the measured
  // rates (units per second) would give equal times. Times within a few per cent of each other
  // leave the ranges alone, so that timer noise does not shuffle units between threads.
  void rebalance() {
    const std::size_t threads = seconds_.size();
    if (threads < 2) return;
    const auto [low, high] = std::minmax_element(seconds_.begin(), seconds_.end());
    if (*low <= 0.0 || *high < 1.03 * *low) return;
    std::vector<double> rate(threads);
    double rate_sum = 0.0;
    for (std::size_t t = 0; t < threads; ++t) {
      const double units = static_cast<double>(bounds_[t + 1] - bounds_[t]);
      rate[t] = std::max(units, 0.5) / seconds_[t];  // an empty range still gets a small rate
      rate_sum += rate[t];
    }
    const double total = static_cast<double>(bounds_.back());
    double share = 0.0;
    for (std::size_t t = 1; t < threads; ++t) {
      share += rate[t - 1] / rate_sum;
      const double target = share * total;
      const double moved = static_cast<double>(bounds_[t]) + 0.5 * (target - static_cast<double>(bounds_[t]));
      bounds_[t] = static_cast<std::size_t>(std::clamp(std::lround(moved), 0L, static_cast<long>(bounds_.back())));
    }
    for (std::size_t t = 1; t < threads; ++t) bounds_[t] = std::max(bounds_[t], bounds_[t - 1]);
  }

 private:
  std::vector<std::size_t> bounds_;  // thread t: units [bounds_[t], bounds_[t + 1])
  std::vector<double> seconds_;
};

}  // namespace staircase::dynamics
