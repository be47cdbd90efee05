// The equilibrium corrections of the SEM path (equilibrium_correction.hpp): modified Newton with a
// held tangent, each iterate the whole increment from the step's start, and the control of the step
// length by the energy residual of the chord.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "staircase/sem/equilibrium_correction.hpp"

namespace staircase {
namespace {

// A one-DOF spring hardening like f(x) = k x + c x^3 under a load F: r = f(x) - F. With the held
// tangent k the iteration contracts at |1 - f'(x*) / k| = 3 c x*^2 / k per correction.
struct Hardening {
  double k = 1.0, c = 0.05, load = 1.0;
  double start = 0.0;  // the step's start
  double x = 0.0;      // the current state: start + increment
  double tangent = 1.0;

  sem::CorrectionHooks hooks() {
    return {[this] { return Eigen::VectorXd::Constant(1, k * x + c * x * x * x - load); },
            [](const Eigen::VectorXd& r) { return std::abs(r[0]); },
            [this](const Eigen::VectorXd& r) { return Eigen::VectorXd::Constant(1, -r[0] / tangent); },
            [this](const Eigen::VectorXd& increment) { x = start + increment[0]; }};
  }
};

TEST(EquilibriumCorrection, HeldTangentConvergesLinearlyToTheTarget) {
  Hardening h;
  Eigen::VectorXd increment = Eigen::VectorXd::Zero(1);
  const auto out = sem::restore_equilibrium(h.hooks(), {1e-13, 40}, increment);
  // x* = 0.9535 (k x + c x^3 = 1): contraction 3 c x*^2 / k = 0.136, from 1 to 1e-13 in about 15.
  EXPECT_TRUE(out.converged);
  EXPECT_LE(out.residual, 1e-13);
  EXPECT_NEAR(h.x + h.c * h.x * h.x * h.x, 1.0, 1e-13);
  EXPECT_EQ(h.x, h.start + increment[0]);  // the state is the step's start moved by the increment
  EXPECT_GE(out.iterations, 12);
  EXPECT_LE(out.iterations, 18);
}

TEST(EquilibriumCorrection, StopsAtTheBudgetOfIterations) {
  Hardening h;
  Eigen::VectorXd increment = Eigen::VectorXd::Zero(1);
  const auto out = sem::restore_equilibrium(h.hooks(), {1e-13, 3}, increment);
  EXPECT_FALSE(out.converged);
  EXPECT_EQ(out.iterations, 3);
  EXPECT_GT(out.residual, 1e-4);  // 0.136^3 of the first out-of-balance force, about 2.5e-3
}

TEST(EquilibriumCorrection, CorrectionThatRaisesTheOutOfBalanceForceIsUndone) {
  Hardening h;
  h.tangent = -1.0;  // a tangent of the wrong sign: the correction runs away from equilibrium
  h.start = 0.5;
  h.x = 0.5;
  Eigen::VectorXd increment = Eigen::VectorXd::Zero(1);
  const double before = std::abs(h.k * h.x + h.c * h.x * h.x * h.x - h.load);
  const auto out = sem::restore_equilibrium(h.hooks(), {1e-13, 12}, increment);
  EXPECT_EQ(out.iterations, 1);
  EXPECT_DOUBLE_EQ(out.residual, before);
  EXPECT_DOUBLE_EQ(h.x, 0.5);
  EXPECT_DOUBLE_EQ(increment[0], 0.0);
}

TEST(EquilibriumCorrection, RoundingFloorScalesWithTheCoordinatesAndTheStiffness) {
  const double eps = std::numeric_limits<double>::epsilon();
  // 10 diameters, K_N = 1e5 P, forces in units of P a = 1: 4 eps 10 1e5 = 8.9e-10.
  EXPECT_NEAR(sem::rounding_floor(10.0, 1e5, 1.0), 4.0 * eps * 1e6, 1e-24);
  EXPECT_NEAR(sem::rounding_floor(20.0, 1e5, 1.0) / sem::rounding_floor(10.0, 1e5, 1.0), 2.0, 1e-12);
}

// A step of dq whose residual is C dq^2 of its work W: after one long measured step the limit is
// 0.8 sqrt(budget / C), whatever the later short steps whose residuals are rounding.
TEST(ChordStepControl, LimitFollowsTheMeasuredThirdOrderResidual) {
  const double budget = 1e-11, c0 = 1e-5;
  sem::ChordStepControl control(budget, c0);
  EXPECT_NEAR(control.limit(), 0.8 * std::sqrt(budget / c0), 1e-15);
  const double c = 4e-5, dq = 0.02, work = 1e-5;
  control.update(dq, work, -c * dq * dq * work, 1e-15);  // residual 1.6e-13, above the rounding
  EXPECT_NEAR(control.limit(), 0.8 * std::sqrt(budget / c), 1e-12);
  // A short step: its residual (1e-16, rounding) would say C = 1e-16 / (1e-7 1e-8) = 0.1.
  control.update(1e-4, 1e-7, 1e-16, 1e-15);
  EXPECT_NEAR(control.limit(), 0.8 * std::sqrt(budget / c), 1e-12);
  // A measured smaller C does not lengthen the steps: the largest is kept.
  control.update(dq, work, -1e-6 * dq * dq * work, 1e-20);
  EXPECT_NEAR(control.limit(), 0.8 * std::sqrt(budget / c), 1e-12);
  // Towards q1 C grows without bound; the steps stop at 1 / sqrt(1e3) of the first limit.
  control.update(dq, work, -1.0 * dq * dq * work, 1e-20);
  EXPECT_NEAR(control.limit(), 0.8 * std::sqrt(budget / (1e3 * c0)), 1e-12);
}

}  // namespace
}  // namespace staircase
