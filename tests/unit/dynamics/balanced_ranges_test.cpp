#include "staircase/dynamics/balanced_ranges.hpp"

#include <gtest/gtest.h>

using staircase::dynamics::BalancedRanges;

namespace {

// Units 0..9 weigh 1 each, 10..19 weigh 3 each: total 40.
double cumulative(std::size_t u) { return u <= 10 ? double(u) : 10.0 + 3.0 * double(u - 10); }

}  // namespace

TEST(BalancedRanges, FirstCutIsAtEqualWeights) {
  BalancedRanges r;
  r.prepare(2, 20, cumulative);
  // Half the weight (20) is reached after unit 13 (10 + 3 * 3 = 19 < 20 <= 22).
  EXPECT_EQ(r.begin(0), 0u);
  EXPECT_EQ(r.end(0), 14u);
  EXPECT_EQ(r.begin(1), 14u);
  EXPECT_EQ(r.end(1), 20u);
}

TEST(BalancedRanges, BoundaryMovesHalfWayTowardEqualTimes) {
  BalancedRanges r;
  r.prepare(2, 100, [](std::size_t u) { return double(u); });
  ASSERT_EQ(r.end(0), 50u);
  // Thread 1 took three times as long for as many units: equal times need 75 units on thread 0;
  // the boundary goes half way, to 62.5, rounded to 63.
  r.record(0, 1.0);
  r.record(1, 3.0);
  r.rebalance();
  EXPECT_EQ(r.end(0), 63u);
  EXPECT_EQ(r.begin(1), 63u);
  EXPECT_EQ(r.end(1), 100u);
  // Kept while the team and the unit count do not change.
  r.prepare(2, 100, [](std::size_t u) { return double(u); });
  EXPECT_EQ(r.end(0), 63u);
  // Times within 3 % of each other leave the ranges alone.
  r.record(0, 1.00);
  r.record(1, 1.02);
  r.rebalance();
  EXPECT_EQ(r.end(0), 63u);
  // Another unit count: cut afresh.
  r.prepare(2, 10, [](std::size_t u) { return double(u); });
  EXPECT_EQ(r.end(0), 5u);
}

TEST(BalancedRanges, RangesStayContiguousAndCoverEveryUnit) {
  BalancedRanges r;
  r.prepare(3, 7, [](std::size_t u) { return double(u); });
  const double times[3][3] = {{1.0, 5.0, 1.0}, {9.0, 1.0, 1.0}, {1.0, 1.0, 40.0}};
  for (const auto& t : times) {
    for (int k = 0; k < 3; ++k) r.record(k, t[k]);
    r.rebalance();
    EXPECT_EQ(r.begin(0), 0u);
    EXPECT_EQ(r.end(2), 7u);
    for (int k = 0; k < 2; ++k) {
      EXPECT_EQ(r.end(k), r.begin(k + 1));
      EXPECT_LE(r.begin(k), r.end(k));
    }
  }
}
