// The energy balance of the SEM path (theory 13.5): the work of the wall loads equals the change
// of the elastic energy of the contact springs plus the frictional dissipation of the sliding
// contacts (docs/theory.md 13.5). With the equilibrium corrections every state of the
// path is an equilibrium state and each step is booked from one to the next: the residual is the
// work of the out-of-balance forces along the chord between them, of third order in the step, so
// the path's falls like the square of the step, and with the steps cut to a budget of 1e-11 of
// their work (test.energy_step_budget) it is at round-off. Without the corrections (the default)
// each step leaves out-of-balance forces of first order, and the residual falls like the step only.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "staircase/dynamics/forces.hpp"
#include "staircase/experiment/protocol_config.hpp"
#include "staircase/experiment/system_builder.hpp"
#include "staircase/io/config.hpp"
#include "staircase/prep/protocol.hpp"
#include "staircase/sem/path_following.hpp"

namespace staircase {
namespace {

// 100 disks, kappa = 1e5, mu = 0.25, frictionless walls, prepared at P = 1 (tolerance 1e-5).
const state::System<2>& sample() {
  static const state::System<2> s = [] {
    const auto config = io::Config::parse("", "test", {"sample.n=100", "contact.kappa=1e5", "sample.seed=3"});
    auto system = experiment::build_system<2>(config);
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

struct Path {
  double max_step = 0.0;               // SemDef::max_step
  double tolerance = 1e-5;             // SemDef::tolerance (without the corrections: their target)
  bool equilibrium_correction = true;  // SemDef::equilibrium_correction
  double energy_step_budget = 0.0;     // SemDef::energy_step_budget
};

std::vector<Row> follow(sem::SlidingRule rule, double max_q, const Path& path) {
  auto s = sample();
  sem::SemDef def;
  def.pressure = 1.0;
  def.max_q = max_q;
  def.record_dq = 0.05;
  def.max_step = path.max_step;
  def.tolerance = path.tolerance;
  def.equilibrium_correction = path.equilibrium_correction;
  def.energy_step_budget = path.energy_step_budget;
  def.parts.sliding_rule = rule;
  std::vector<Row> rows;
  const auto outcome = sem::follow_path(s, def, [&](state::System<2>& sys, const sem::SemPoint& p) {
    rows.push_back({p.q, p.energy, dynamics::elastic_energy(sys)});
  });
  EXPECT_TRUE(outcome.reached_max_q) << outcome.reason;
  EXPECT_GT(outcome.events, 10);  // the path crosses events: contacts reach the cone (measured 18 to 34)
  return rows;
}

const char* name(sem::SlidingRule rule) { return rule == sem::SlidingRule::associated ? "associated" : "non-associated"; }

// The rows of a path to q = 0.3 P: positive work and elastic change, abs(residual) below `bound`
// times the work of the whole path at every row, little energy lost at status changes, and the
// dissipation of each sliding rule: non-associated sliding dissipates (6.2 % of the work at 0.3 P);
// associated sliding dissipates nothing, as the plastic displacement is normal to the Coulomb cone,
// a cone through the origin: F . dv_p = lambda f(F) = 0. Returns the largest abs(residual) / work.
double check_balance(sem::SlidingRule rule, const std::vector<Row>& rows, double bound) {
  EXPECT_EQ(rows.size(), 7u);
  const double total_work = rows.back().energy.boundary_work;
  double worst = 0.0;
  for (std::size_t k = 1; k < rows.size(); ++k) {  // row 0: the start, all zero
    const Row& r = rows[k];
    const auto& e = r.energy;
    EXPECT_GT(e.boundary_work, 0.0) << name(rule) << " q = " << r.q;
    EXPECT_GT(e.elastic_change, 0.0);
    EXPECT_LT(std::abs(e.residual), bound * total_work) << name(rule) << " q = " << r.q;
    EXPECT_LT(std::abs(e.released), 1e-7 * e.boundary_work) << name(rule) << " q = " << r.q;
    worst = std::max(worst, std::abs(e.residual) / total_work);
  }
  const auto& last = rows.back().energy;
  if (rule == sem::SlidingRule::non_associated) {
    EXPECT_GT(last.friction_dissipation, 0.03 * last.boundary_work);
    // Without dilation the network's springs are the DEM's: the same elastic energy (rattlers aside).
    for (const Row& r : rows) EXPECT_NEAR(r.energy.elastic_energy, r.dem_elastic_energy, 1e-9 * r.dem_elastic_energy);
  } else {
    EXPECT_LT(std::abs(last.friction_dissipation), 10.0 * bound * last.boundary_work);
  }
  std::printf("%s: W %.6e, dE %.6e, D %.6e, largest abs(residual) / W of the path %.3g\n", name(rule), last.boundary_work,
              last.elastic_change, last.friction_dissipation, worst);
  return worst;
}

// The event-to-event path corrected to equilibrium (test.equilibrium_correction = true), to 0.3 P:
// the residual is the third-order work of the chords of the long steps (up to 0.03 P between events
// and records here): below 4e-8 of the path's work at every row (measured 1.7e-8 and
// 1.4e-8; 2.3e-7 and 2.6e-7 without the corrections, most of it the work of the prepared state's
// out-of-balance forces along the first segment).
TEST(SemEnergy, BalanceHoldsAlongThePathUnderBothSlidingRules) {
  for (auto rule : {sem::SlidingRule::non_associated, sem::SlidingRule::associated})
    check_balance(rule, follow(rule, 0.3, Path{}), 4e-8);
}

// The energy balance at round-off: steps cut so that each leaves a residual below 1e-11 of its work
// (test.energy_step_budget = 1e-11; about 6 times the corrections of the event-to-event path here). The
// floor: each contact's energy is computed from an overlap h rounded by eps a (a the diameter), a
// relative rounding 2 eps a / h = 2e-11 at kappa = 1e5, so the balance of the path cannot be
// asserted much below 1e-10 of its work. Measured 2.8e-11 and 2.7e-11.
TEST(SemEnergy, BalanceHoldsAtRoundOffWithTheStepBudget) {
  Path path;
  path.energy_step_budget = 1e-11;
  for (auto rule : {sem::SlidingRule::non_associated, sem::SlidingRule::associated})
    check_balance(rule, follow(rule, 0.3, path), 1e-10);
}

// Steps cut finer than the events, to q = 0.2 P. With the corrections the residual falls like the
// square of the step (each step's, the work of the out-of-balance forces along its chord, is of
// third order in it): measured ratio 17.6 and 12.4 for a step 4 times shorter. Without them (tolerance
// 1e-9, so that the corrections leave no floor) each step leaves out-of-balance forces of first
// order, whose work is of second order: the residual falls like the step (measured 4.1 under both
// rules; a second-order residual would give 16, a floor 1).
TEST(SemEnergy, ResidualFallsLikeTheSquareOfTheStepLength) {
  for (bool corrected : {true, false}) {
    for (auto rule : {sem::SlidingRule::non_associated, sem::SlidingRule::associated}) {
      Path coarse_path, fine_path;
      coarse_path.max_step = 4e-3;
      fine_path.max_step = 1e-3;
      coarse_path.equilibrium_correction = fine_path.equilibrium_correction = corrected;
      if (!corrected) coarse_path.tolerance = fine_path.tolerance = 1e-9;
      const auto coarse = follow(rule, 0.2, coarse_path).back().energy;
      const auto fine = follow(rule, 0.2, fine_path).back().energy;
      const double ratio = coarse.residual / fine.residual;
      std::printf("%s, %s: residual %.3e (step 4e-3 P), %.3e (1e-3 P), ratio %.2f; %.2g of the work\n", name(rule),
                  corrected ? "corrected" : "uncorrected", coarse.residual, fine.residual, ratio,
                  fine.residual / fine.boundary_work);
      if (corrected) {
        EXPECT_GT(ratio, 8.0) << name(rule);
        EXPECT_LT(ratio, 32.0) << name(rule);
        EXPECT_LT(std::abs(fine.residual), 1e-10 * fine.boundary_work) << name(rule);  // measured 1.3e-11, 2.3e-11
      } else {
        EXPECT_GT(ratio, 2.5) << name(rule);
        EXPECT_LT(ratio, 8.0) << name(rule);
        EXPECT_LT(std::abs(fine.residual), 5e-8 * fine.boundary_work) << name(rule);  // measured 2.2e-8, 2.3e-8
      }
    }
  }
}

}  // namespace
}  // namespace staircase
