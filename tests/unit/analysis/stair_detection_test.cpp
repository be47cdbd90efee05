// The first stair of a stress-controlled curve: a strain step many times the typical step of the
// increments before it, found on steps that change slowly (regime I) and not on a lone small jump.
#include "staircase/analysis/stair_detection.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace staircase::analysis {
namespace {

// Steps of 1e-6 growing by 1 % per increment, with the given step at increment `at` (q = k dq).
void curve(std::vector<double>& q, std::vector<double>& e, int at, double jump, int rows = 60) {
  q.assign(1, 0.0);
  e.assign(1, 0.0);
  double step = 1e-6;
  for (int k = 1; k < rows; ++k) {
    step *= 1.01;
    q.push_back(1e-3 * k);
    e.push_back(e.back() + (k == at ? jump : step));
  }
}

TEST(FirstStair, FindsTheIncrementWhoseStepJumps) {
  std::vector<double> q, e;
  curve(q, e, 40, 2e-5);
  const FirstStair s = first_stair(q, e);
  ASSERT_TRUE(s.found);
  EXPECT_DOUBLE_EQ(s.q, 0.040);
  EXPECT_DOUBLE_EQ(s.q_before, 0.039);
  EXPECT_DOUBLE_EQ(s.strain_step, 2e-5);
  EXPECT_NEAR(s.typical_step, 1e-6 * std::pow(1.01, 35), 1e-9);  // the median of steps 29 to 39 is step 34 or 35
}

TEST(FirstStair, IgnoresSmoothGrowthAndSmallJumps) {
  std::vector<double> q, e;
  curve(q, e, 30, 3e-6);  // three times the step: not a stair at ratio 5
  EXPECT_FALSE(first_stair(q, e).found);
  EXPECT_TRUE(first_stair(q, e, 2.0).found);  // but one at ratio 2
}

TEST(FirstStair, AJumpJustBeforeDoesNotHideTheStair) {
  // A step of about 2.5 times the typical one at 39, then about 6.5 times at 40: the median of the
  // 10 before is still the typical step, so 40 is a stair (against the step before alone, 2.6).
  std::vector<double> q, e;
  curve(q, e, 40, 6.0e-6 * 1.5);
  e[39] += 2e-6;
  for (std::size_t k = 40; k < e.size(); ++k) e[k] += 2e-6;
  const FirstStair s = first_stair(q, e);
  ASSERT_TRUE(s.found);
  EXPECT_DOUBLE_EQ(s.q, 0.040);
}

TEST(FirstStair, ReadsTheFirstLoadingBranchOfACurveCsv) {
  std::vector<double> q, e;
  curve(q, e, 40, 2e-5);
  std::string csv = "eps_1,q_over_p,stage\n";
  for (std::size_t k = 0; k < q.size(); ++k) csv += std::to_string(e[k]) + "," + std::to_string(q[k]) + ",loading\n";
  // An unloading branch after it: not read.
  csv += "0.0,0.0,unloading\n";
  const FirstStair s = first_stair_of_curve(csv);
  ASSERT_TRUE(s.found);
  EXPECT_NEAR(s.q, 0.040, 1e-9);
  EXPECT_FALSE(first_stair_of_curve("eps_1,stage\n0,loading\n").found);  // no q column
}

TEST(FirstStair, AnIncrementThatDidNotReachEquilibriumIsTheStairWhenItsStrainAlreadyJumped) {
  // Smooth rows to q = 0.059; the increment to 0.060 ran out of steps with the strain 20 typical
  // steps on (a slow rearrangement): the stair, unfinished. With 2 typical steps only it is none.
  std::vector<double> q, e;
  curve(q, e, -1, 0.0);
  const double typical = 1e-6 * std::pow(1.01, 55);  // the median of steps 50 to 59
  FirstStair s = first_stair(q, e, 5.0, 10, UnfinishedIncrement{0.060, e.back() + 20.0 * typical});
  ASSERT_TRUE(s.found);
  EXPECT_TRUE(s.unfinished);
  EXPECT_DOUBLE_EQ(s.q, 0.060);
  EXPECT_DOUBLE_EQ(s.q_before, q.back());
  EXPECT_NEAR(s.strain_step / s.typical_step, 20.0, 1e-6);
  EXPECT_FALSE(first_stair(q, e, 5.0, 10, UnfinishedIncrement{0.060, e.back() + 2.0 * typical}).found);
  // A stair in the rows comes first, and is not unfinished.
  curve(q, e, 40, 2e-5);
  s = first_stair(q, e, 5.0, 10, UnfinishedIncrement{0.060, e.back() + 1.0});
  ASSERT_TRUE(s.found);
  EXPECT_FALSE(s.unfinished);
  EXPECT_DOUBLE_EQ(s.q, 0.040);
}

TEST(FirstStair, TheUnfinishedIncrementOfACurveFollowsItsFirstLoadingBranchOnly) {
  std::vector<double> q, e;
  curve(q, e, -1, 0.0);
  std::string csv = "eps_1,q_over_p,stage\n";
  for (std::size_t k = 0; k < q.size(); ++k) csv += std::to_string(e[k]) + "," + std::to_string(q[k]) + ",loading\n";
  const UnfinishedIncrement stalled{0.060, e.back() + 1e-3};
  const FirstStair s = first_stair_of_curve(csv, 5.0, 10, stalled);
  ASSERT_TRUE(s.found);
  EXPECT_TRUE(s.unfinished);
  EXPECT_NEAR(s.q, 0.060, 1e-12);
  // After an unloading branch the increment that stalled is not the first branch's next one.
  EXPECT_FALSE(first_stair_of_curve(csv + "0.0,0.0,unloading\n", 5.0, 10, stalled).found);
}

// Peaks of the kinetic energy of each increment, 1e-11 growing by 2 % per increment (the load step
// alone), with the given peak at increment `at`; the first row, the state before loading, has none.
std::vector<double> peaks(int at, double peak, int rows = 60) {
  std::vector<double> out(1, 0.0);
  double typical = 1e-11;
  for (int k = 1; k < rows; ++k) {
    typical *= 1.02;
    out.push_back(k == at ? peak : typical);
  }
  return out;
}

TEST(FirstBurst, FindsTheIncrementWhoseKineticEnergyPeakJumps) {
  std::vector<double> q, e;
  curve(q, e, -1, 0.0);
  const std::vector<double> ke = peaks(45, 2e-8);
  const FirstBurst b = first_burst(q, ke);
  ASSERT_TRUE(b.found);
  EXPECT_DOUBLE_EQ(b.q, 0.045);
  EXPECT_DOUBLE_EQ(b.q_before, 0.044);
  EXPECT_NEAR(b.typical_energy, 1e-11 * std::pow(1.02, 40), 1e-20);  // the median of peaks 35 to 44
  // Smooth growth, or a peak of 50 times the median, is none at the default ratio 100.
  EXPECT_FALSE(first_burst(q, peaks(-1, 0.0)).found);
  const double fifty = 50.0 * 1e-11 * std::pow(1.02, 40);
  EXPECT_FALSE(first_burst(q, peaks(45, fifty)).found);
  EXPECT_TRUE(first_burst(q, peaks(45, fifty), 20.0).found);
}

TEST(FirstBurst, ZeroPeaksGiveNoTypicalValue) {
  // Increments that did not move the grains (a zero peak) are left out of the median; with fewer
  // than three moving ones before it no increment is a burst.
  const std::vector<double> q{0.0, 1e-3, 2e-3, 3e-3, 4e-3, 5e-3};
  EXPECT_FALSE(first_burst(q, {0.0, 0.0, 1e-11, 0.0, 1e-11, 1e-6}).found);
  const FirstBurst b = first_burst(q, {0.0, 1e-11, 1e-11, 0.0, 1e-11, 1e-6});
  ASSERT_TRUE(b.found);
  EXPECT_DOUBLE_EQ(b.q, 5e-3);
}

TEST(FirstBurst, ReadsTheFirstLoadingBranchOfACurveCsv) {
  std::vector<double> q, e;
  curve(q, e, -1, 0.0);
  const std::vector<double> ke = peaks(45, 2e-8);
  std::string csv = "q_over_p,eps_1,peak_kinetic_energy,stage\n";
  for (std::size_t k = 0; k < q.size(); ++k)
    csv += std::to_string(q[k]) + "," + std::to_string(e[k]) + "," + std::to_string(ke[k] * 1e11) + ",loading\n";
  const FirstBurst b = first_burst_of_curve(csv);
  ASSERT_TRUE(b.found);
  EXPECT_NEAR(b.q, 0.045, 1e-9);
  // A burst after an unloading row is not on the first branch; no energy column, no burst.
  std::string early = "q_over_p,eps_1,peak_kinetic_energy,stage\n";
  for (std::size_t k = 0; k < 30; ++k)
    early += std::to_string(q[k]) + "," + std::to_string(e[k]) + "," + std::to_string(ke[k] * 1e11) + ",loading\n";
  EXPECT_FALSE(first_burst_of_curve(early + "0.0,0.0,1e9,unloading\n").found);
  EXPECT_FALSE(first_burst_of_curve("q_over_p,eps_1,stage\n0,0,loading\n").found);
  EXPECT_FALSE(first_stair_of_curve("q_over_p,peak_kinetic_energy,stage\n0,0,loading\n").found);  // no strain column
}

}  // namespace
}  // namespace staircase::analysis
