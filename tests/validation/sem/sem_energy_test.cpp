// The energy balance of the SEM path (issue 6, SPEC 4): the work of the wall loads equals the change
// of the elastic energy of the contact springs plus the frictional dissipation of the sliding
// contacts. Its residual is not round-off: each linear step leaves out-of-balance forces before
// its Newton corrections, and their work is of second order in the step, so the residual of a path
// falls like its step length (docs/theory.md 13.5). Both are checked: the residual of the
// event-to-event path at the default tolerance, and its first-order fall as the steps are cut finer.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "staircase/dynamics/forces.hpp"
#include "staircase/experiment/protocol_config.hpp"
#include "staircase/io/config.hpp"
#include "staircase/io/system_builder.hpp"
#include "staircase/prep/protocol.hpp"
#include "staircase/sem/path_following.hpp"

namespace staircase {
namespace {

// 100 disks, kappa = 1e5, mu = 0.25, frictionless walls, prepared at P = 1 (tolerance 1e-5).
const dynamics::System<2>& sample() {
  static const dynamics::System<2> s = [] {
    const auto config = io::Config::parse("", "test", {"sample.n=100", "contact.kappa=1e5", "sample.seed=3"});
    auto system = io::build_system<2>(config);
    const auto outcome = prep::run_protocol<2>(system, experiment::protocol_from<2>(config, system));
    if (!outcome.converged) throw std::runtime_error("preparation failed: " + outcome.reason);
    system.cell.h_start = system.cell.h;
    return system;
  }();
  return s;
}

struct Row {
  double q;
  sem::EnergyBalance energy;
  double dem_elastic_energy;  // the DEM's view of the written-back state
};

std::vector<Row> follow(sem::SlidingRule rule, double max_q, double max_step, double tolerance) {
  auto s = sample();
  sem::SemDef def;
  def.pressure = 1.0;
  def.max_q = max_q;
  def.record_dq = 0.05;
  def.max_step = max_step;
  def.tolerance = tolerance;
  def.parts.sliding_rule = rule;
  std::vector<Row> rows;
  const auto outcome = sem::follow_path(s, def, [&](dynamics::System<2>& sys, const sem::SemPoint& p) {
    rows.push_back({p.q, p.energy, dynamics::elastic_energy(sys)});
  });
  EXPECT_TRUE(outcome.reached_max_q) << outcome.reason;
  EXPECT_GT(outcome.events, 10);  // the path crosses events: contacts reach the cone (measured 18 to 34)
  return rows;
}

const char* name(sem::SlidingRule rule) { return rule == sem::SlidingRule::associated ? "associated" : "non-associated"; }

// The event-to-event path as the CLI runs it (tolerance 1e-5), to q = 0.3 P: the residual stays
// below 4e-7 of the work of the whole path at every row (measured: 2.3e-7 and 2.6e-7, reached at the
// first row; most of it is the work of the prepared state's out-of-balance forces along the first
// segment). Non-associated sliding dissipates (6.2 % of the work at 0.3 P); associated sliding
// dissipates nothing, as the plastic displacement is normal to the Coulomb cone, a cone through the
// origin: F . dv_p = lambda f(F) = 0 (measured: 8e-8 of the work, the first-order error of the steps).
TEST(SemEnergy, BalanceHoldsAlongThePathUnderBothSlidingRules) {
  for (auto rule : {sem::SlidingRule::non_associated, sem::SlidingRule::associated}) {
    const auto rows = follow(rule, 0.3, 0.0, 1e-5);
    ASSERT_EQ(rows.size(), 7u);
    const double total_work = rows.back().energy.boundary_work;
    double worst = 0.0;
    for (std::size_t k = 1; k < rows.size(); ++k) {  // row 0: the start, all zero
      const Row& r = rows[k];
      const auto& e = r.energy;
      ASSERT_GT(e.boundary_work, 0.0) << name(rule) << " q = " << r.q;
      EXPECT_GT(e.elastic_change, 0.0);
      EXPECT_LT(std::abs(e.residual), 4e-7 * total_work) << name(rule) << " q = " << r.q;
      EXPECT_LT(std::abs(e.released), 1e-7 * e.boundary_work) << name(rule) << " q = " << r.q;
      worst = std::max(worst, std::abs(e.residual) / total_work);
    }
    const auto& last = rows.back().energy;
    if (rule == sem::SlidingRule::non_associated) {
      EXPECT_GT(last.friction_dissipation, 0.03 * last.boundary_work);
      // Without dilation the network's springs are the DEM's: the same elastic energy (rattlers aside).
      for (const Row& r : rows) EXPECT_NEAR(r.energy.elastic_energy, r.dem_elastic_energy, 1e-9 * r.dem_elastic_energy);
    } else {
      EXPECT_LT(std::abs(last.friction_dissipation), 1e-6 * last.boundary_work);
    }
    std::printf("%s: W %.6e, dE %.6e, D %.6e, largest abs(residual) / W of the path %.3g\n", name(rule), last.boundary_work,
                last.elastic_change, last.friction_dissipation, worst);
  }
}

// Steps cut finer than the events (tolerance 1e-9, so that the corrections leave no floor): the
// residual at q = 0.2 P falls like the step, as the work of the out-of-balance forces that each
// step leaves is of second order in it (first order for the whole path). Measured ratio for a
// step 4 times shorter: 4.1 under both rules; a second-order residual would give 16, a floor 1.
TEST(SemEnergy, ResidualFallsLikeTheStepLength) {
  for (auto rule : {sem::SlidingRule::non_associated, sem::SlidingRule::associated}) {
    const auto coarse = follow(rule, 0.2, 4e-3, 1e-9).back().energy;
    const auto fine = follow(rule, 0.2, 1e-3, 1e-9).back().energy;
    const double ratio = coarse.residual / fine.residual;
    std::printf("%s: residual %.3e (step 4e-3 P), %.3e (1e-3 P), ratio %.2f; %.2g of the work\n", name(rule),
                coarse.residual, fine.residual, ratio, fine.residual / fine.boundary_work);
    EXPECT_GT(ratio, 2.5) << name(rule);
    EXPECT_LT(ratio, 8.0) << name(rule);
    EXPECT_LT(std::abs(fine.residual), 5e-8 * fine.boundary_work) << name(rule);  // measured 2.2e-8, 2.3e-8
  }
}

}  // namespace
}  // namespace staircase
