// Energy conservation of a frictionless, undamped granular gas in a periodic cell: with conservative
// contact forces (theory 4.2: linear with zeta = 0 and mu = 0, or Hertz) the total energy
//   E = sum (m v^2 / 2 + I w^2 / 2) + sum over contacts of the stored elastic energy
// is a constant of the motion. Velocity Verlet is symplectic for these forces: E fluctuates by
// O((omega_0 dt)^2) of the energy held in the contacts at any moment. Each contact opening or
// closing inside a step adds a small error of either sign (larger for the linear spring, whose
// stiffness jumps at h = 0, than for Hertz, whose force is smooth there), so E wanders slowly. The
// energy ledger (theory 8.6, energy balance) must book no dissipation and no boundary work.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <set>

#include "random_gas.hpp"
#include "test_seed.hpp"
#include "staircase/dynamics/forces.hpp"
#include "staircase/dynamics/integrator.hpp"

using namespace staircase;
using scenarios::test_seed;

namespace {

struct GasRun {
  double max_relative_deviation;  // max |E(t) - E(0)| / E(0)
  double final_relative_deviation;
  std::int64_t collisions;
  int grains;
};

// Runs the gas; with `ledger`, the dissipation booked so far is added to E (energy balance of theory 8.6),
// otherwise the ledger must stay empty.
GasRun run_gas(const contact::ContactModel& model, double typical_overlap, double duration, std::uint64_t seed,
               bool ledger = false, double steps_per_period = 50.0) {
  scenarios::RandomGasDef def;
  def.grains = 200;
  def.diameter_min = 0.8;
  def.diameter_max = 1.0;
  def.solid_fraction = 0.25;
  def.rms_speed = 1.0;
  def.seed = seed;
  auto s = scenarios::random_gas_periodic<3>(def, model);
  s.time_step = dynamics::shortest_contact_period(s, typical_overlap) / steps_per_period;
  dynamics::prepare(s);
  auto total = [&] {
    const double booked = ledger ? s.energy.damping_dissipation + s.energy.friction_dissipation : 0.0;
    return dynamics::grain_kinetic_energy(s) + dynamics::elastic_energy(s) + booked;
  };
  const double e0 = total();
  GasRun r{0.0, 0.0, 0, def.grains};
  std::set<std::uint64_t> touching, now;
  const auto steps = static_cast<std::int64_t>(duration / s.time_step);
  for (std::int64_t k = 0; k < steps; ++k) {
    dynamics::step(s);
    now.clear();
    for (std::size_t c = 0; c < s.pairs.size(); ++c)
      if (s.pairs.history.normal_force[c] > 0.0) {
        now.insert(s.pairs.key(c));
        if (!touching.count(s.pairs.key(c))) ++r.collisions;
      }
    touching.swap(now);
    if (k % 20 == 0) r.max_relative_deviation = std::max(r.max_relative_deviation, std::abs(total() - e0) / e0);
  }
  r.final_relative_deviation = std::abs(total() - e0) / e0;
  if (ledger) {
    std::printf("  dissipated: viscous %.3g, friction %.3g of E(0) = %.3g\n", s.energy.damping_dissipation / e0,
                s.energy.friction_dissipation / e0, e0);
  } else {
    EXPECT_EQ(s.energy.damping_dissipation, 0.0);
    EXPECT_EQ(s.energy.friction_dissipation, 0.0);
  }
  EXPECT_EQ(s.energy.boundary_work, 0.0);
  EXPECT_EQ(s.energy.boundary_dissipation, 0.0);
  std::printf("  [closed form] %lld collisions (%.1f per grain): max |dE|/E = %.2e, final |dE|/E = %.2e\n",
              static_cast<long long>(r.collisions), 2.0 * r.collisions / r.grains, r.max_relative_deviation,
              r.final_relative_deviation);
  return r;
}

}  // namespace

TEST(GasEnergy, FrictionlessUndampedLinearGasConservesEnergy) {
  contact::ContactModel model;
  model.elastic = contact::LinearSpring{1e4, 5e3};  // K_T is inert: mu = 0
  const GasRun r = run_gas(model, 0.0, 20.0, test_seed(20240601));
  EXPECT_GT(r.collisions, 5 * r.grains / 2) << "the gas must undergo at least 5 collisions per grain";
  // dt = T/50, about 90 collisions per grain: max |dE|/E is 5e-4 to 1.3e-3 over seeds 1-5 and 20240601.
  // A force inconsistent with the stored energy (a wrong factor in either) misses by 1e-2 or more.
  EXPECT_LT(r.max_relative_deviation, 3e-3);
  EXPECT_LT(r.final_relative_deviation, 3e-3);
}

TEST(GasEnergy, FrictionlessUndampedHertzGasConservesEnergy) {
  contact::ContactModel model;
  model.elastic = contact::HertzMindlin{1.8e5, 0.3};
  const GasRun r = run_gas(model, 0.01, 20.0, test_seed(20240602));
  EXPECT_GT(r.collisions, 5 * r.grains / 2);
  // Measured: max |dE|/E from 7e-5 to 2.2e-4 over seeds 1-5 and 20240602.
  EXPECT_LT(r.max_relative_deviation, 1e-3);
  EXPECT_LT(r.final_relative_deviation, 1e-3);
}

TEST(GasEnergy, DampedFrictionalGasClosesEnergyLedger) {
  // Kinetic + elastic + booked viscous and frictional dissipation stays equal to E(0) while the gas
  // loses three quarters of its energy. The booking is first order in dt (the viscous force of step
  // n+1 is booked with v_(n+1/2), the grains see it during the kicks around t_(n+1)): 1.2e-3 of E(0)
  // at T/100, 3.6e-4 to 6e-4 at T/200 (seeds 1-5 and 20240603).
  contact::ContactModel model;
  model.elastic = contact::LinearSpring{1e4, 5e3};
  model.friction_coefficient = 0.3;
  model.damping_ratio = 0.05;
  const GasRun r = run_gas(model, 0.0, 3.0, test_seed(20240603), true, 200.0);
  EXPECT_LT(r.max_relative_deviation, 1e-3);
}

TEST(GasEnergy, DampedFrictionalHertzGasClosesEnergyLedger) {
  // As above with Hertz-Mindlin, where K_T changes with the overlap: the energy |F_T|^2 / (2 K_T)
  // lost by the Mindlin rescaling (K_T dropping) and by keeping F_T while K_T grows is booked as
  // friction. Left out, the second one leaves about 1e-2 of E(0) unaccounted for here, whatever dt;
  // with it, the gap is first order in dt: 3.4e-3 at T/100, 1.7e-3 to 1.9e-3 at T/200 (seeds 1-5 and
  // 20240604).
  contact::ContactModel model;
  model.elastic = contact::HertzMindlin{1.8e5, 0.3};
  model.friction_coefficient = 0.3;
  model.damping_ratio = 0.05;
  const GasRun r = run_gas(model, 0.01, 3.0, test_seed(20240604), true, 200.0);
  EXPECT_LT(r.max_relative_deviation, 3e-3);
}
