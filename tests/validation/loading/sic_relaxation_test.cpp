// The relaxation of SIC increments (theory 9.8): with the walls undamped during the test (the
// default) a rearrangement of regime II ends in equilibrium in several times fewer time steps than
// with the preparation's viscous walls, while what the test measures stays: the same first stair,
// the same regime I strains to the resolution of the equilibrium tolerance.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "prepared_sample.hpp"
#include "staircase/analysis/stair_detection.hpp"
#include "staircase/experiment/system_builder.hpp"
#include "staircase/loading/biaxial_sic.hpp"

namespace staircase {
namespace {

struct SicRun {
  std::vector<double> q, eps_1;
  std::vector<long long> steps;
};

// 100 disks, seed 4 (the sample of SemQ1.EndsWhereSicDemMeetsItsFirstStair: first stair at 0.718),
// SIC at dq = 1e-3 P to q/P = 0.78 with the walls' damping ratio given.
SicRun sic(double wall_damping_ratio) {
  static const state::System<2> sample = scenarios::prepared_sample<2>({"sample.n=100", "sample.seed=4"});
  state::System<2> s = sample;
  experiment::set_boundary_damping(s, wall_damping_ratio, 1.0);
  loading::SicDef def;
  def.pressure = 1.0;
  def.dq = 1e-3;
  def.max_q = 0.78;
  def.relaxation.criterion.tolerance = 1e-5;
  def.relaxation.criterion.reference_pressure = 1.0;
  def.relaxation.max_steps = 1000000;
  SicRun run;
  const auto outcome = loading::run_sic_test<2>(
      s, def, [&](state::System<2>& sys, const loading::SicPoint& point, const dynamics::EquilibriumReport&) {
        run.q.push_back(point.q);
        run.eps_1.push_back(sys.cell.strain()[1]);
        run.steps.push_back(point.relaxation_steps);
      });
  EXPECT_TRUE(outcome.complete) << outcome.reason;
  return run;
}

long long steps_from(const SicRun& run, double q) {
  long long total = 0;
  for (std::size_t k = 0; k < run.q.size(); ++k)
    if (run.q[k] >= q - 1e-12) total += run.steps[k];
  return total;
}

TEST(SicRelaxation, UndampedWallsEndRearrangementsFasterWithTheSameStair) {
  const SicRun damped = sic(0.5), undamped = sic(0.0);
  ASSERT_EQ(damped.q.size(), undamped.q.size());
  const auto stair_damped = analysis::first_stair(damped.q, damped.eps_1);
  const auto stair_undamped = analysis::first_stair(undamped.q, undamped.eps_1);
  ASSERT_TRUE(stair_damped.found && stair_undamped.found);
  EXPECT_NEAR(stair_undamped.q, stair_damped.q, 1.5e-3);  // the same increment
  const long long regime_two_damped = steps_from(damped, stair_damped.q);
  const long long regime_two_undamped = steps_from(undamped, stair_damped.q);
  std::printf("first stair %.4f / %.4f; regime II time steps %lld damped, %lld undamped (%.1f times fewer)\n",
              stair_damped.q, stair_undamped.q, regime_two_damped, regime_two_undamped,
              static_cast<double>(regime_two_damped) / static_cast<double>(regime_two_undamped));
  EXPECT_LT(5 * regime_two_undamped, regime_two_damped);
  // Regime I: the strains of each increment agree to the resolution of the tolerance 1e-5 P
  // (about 1e-10 of strain over the eps_1 of 1e-5 at q = 0.5 P).
  for (std::size_t k = 0; k < damped.q.size(); ++k) {
    if (damped.q[k] < 0.1 || damped.q[k] > 0.6) continue;
    EXPECT_NEAR(undamped.eps_1[k] / damped.eps_1[k], 1.0, 1e-3) << "q/P = " << damped.q[k];
  }
}

}  // namespace
}  // namespace staircase
