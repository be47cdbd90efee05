// dynamics::check_equilibrium (theory 8.5): each grain's net force below tol P a^(d-1), net torque below
// tol P a^d, stress-driven axes within tol P of their targets, and the kinetic energy per grain
// (in units of P a^d) below its bound; the report gives each measure in those units.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "square_lattice.hpp"
#include "staircase/dynamics/equilibrium.hpp"
#include "staircase/dynamics/forces.hpp"
#include "staircase/dynamics/integrator.hpp"

using namespace staircase;

namespace {

template <int D>
state::System<D> lattice(bool walls = false) {
  contact::ContactModel model = scenarios::soft_springs();
  model.friction_coefficient = 0.3;
  scenarios::SquareLatticeDef def;
  def.cells_per_side = 3;
  def.radius = 0.5;
  def.overlap = 0.01;
  def.walls = walls;
  auto s = scenarios::square_lattice<D>(def, model);
  dynamics::prepare(s);
  return s;
}

// Lattice pressure K_N h / (2R - h) (2D).
constexpr double kPressure2D = 1e3 * 0.01 / 0.99;

}  // namespace

TEST(Equilibrium, CompressedLatticeIsInEquilibrium) {
  auto s = lattice<2>();
  dynamics::EquilibriumCriterion c;
  c.tolerance = 1e-9;
  c.reference_pressure = kPressure2D;
  const dynamics::EquilibriumReport r = dynamics::check_equilibrium(s, c);
  EXPECT_TRUE(r.satisfied);
  EXPECT_LT(r.max_force, 1e-12);
  EXPECT_LT(r.max_torque, 1e-12);
  EXPECT_EQ(r.kinetic_energy, 0.0);
}

TEST(Equilibrium, ReportsForceAndTorqueInUnitsOfPressureAndDiameter) {
  for (int d : {2, 3}) {
    auto check = [&](auto s) {
      constexpr int D = decltype(s)::dimension;
      for (std::size_t g = 0; g < s.particles.size(); ++g) {
        for (int a = 0; a < D; ++a) s.particles.f[a][g] = 0.0;
        for (int a = 0; a < kRotationDofs<D>; ++a) s.particles.torque[a][g] = 0.0;
      }
      s.particles.f[0][4] = 3e-3;
      s.particles.f[1][4] = -4e-3;  // |F| = 5e-3
      s.particles.torque[0][7] = 2e-4;
      dynamics::EquilibriumCriterion c;
      c.reference_pressure = 2.0;
      // Default a: the largest diameter (1.0); then an explicit a = 0.5.
      for (double a : {0.0, 0.5}) {
        c.reference_diameter = a;
        const double diameter = a > 0.0 ? a : 1.0;
        c.tolerance = 1.0;
        const dynamics::EquilibriumReport r = dynamics::check_equilibrium(s, c);
        EXPECT_NEAR(r.max_force, 5e-3 / (2.0 * std::pow(diameter, D - 1)), 1e-15) << "d = " << D;
        EXPECT_NEAR(r.max_torque, 2e-4 / (2.0 * std::pow(diameter, D)), 1e-15) << "d = " << D;
        // The criterion is strict on each measure.
        c.tolerance = 1.01 * std::max(r.max_force, r.max_torque);
        EXPECT_TRUE(dynamics::check_equilibrium(s, c).satisfied);
        c.tolerance = 0.99 * std::max(r.max_force, r.max_torque);
        EXPECT_FALSE(dynamics::check_equilibrium(s, c).satisfied);
        c.tolerance = 0.99 * std::min(r.max_force, r.max_torque);
        EXPECT_FALSE(dynamics::check_equilibrium(s, c).satisfied);
      }
    };
    if (d == 2) check(lattice<2>());
    else check(lattice<3>());
  }
}

TEST(Equilibrium, DisplacedGrainIsOutOfBalance) {
  // Moving one grain by delta along x changes its two x contacts by -+ delta (net -2 K_N delta) and
  // turns its two y contacts by delta / s (s = 2R - h), whose forces K_N h then push it on by
  // 2 K_N h delta / s: |F| = 2 K_N delta (1 - h / s), to second order in delta.
  auto s = lattice<2>();
  const double delta = 1e-4;
  s.particles.set_position(4, s.particles.position(4) + Vec<2>(delta, 0.0));
  dynamics::evaluate_forces(s);
  dynamics::EquilibriumCriterion c;
  c.reference_pressure = kPressure2D;
  c.tolerance = 1e-5;
  const dynamics::EquilibriumReport r = dynamics::check_equilibrium(s, c);
  EXPECT_FALSE(r.satisfied);
  const double expected = 2.0 * 1e3 * delta * (1.0 - 0.01 / 0.99);
  EXPECT_NEAR(r.max_force * kPressure2D / expected, 1.0, 1e-6);
}

TEST(Equilibrium, StressDrivenAxesMustMatchTheirTargets) {
  // Periodic: the Love-Weber stress K_N h / (2R - h) against a target 10% above it on axis 0; axis 1
  // strain-driven, not checked.
  auto s = lattice<2>();
  s.cell.driver[0].control = geometry::AxisControl::stress;
  s.cell.driver[0].target_stress = 1.1 * kPressure2D;
  dynamics::EquilibriumCriterion c;
  c.reference_pressure = kPressure2D;
  c.tolerance = 1e-5;
  dynamics::EquilibriumReport r = dynamics::check_equilibrium(s, c);
  EXPECT_NEAR(r.stress_error, 0.1, 1e-12);
  EXPECT_FALSE(r.satisfied);
  s.cell.driver[0].target_stress = kPressure2D * (1.0 + 1e-7);
  r = dynamics::check_equilibrium(s, c);
  EXPECT_NEAR(r.stress_error, 1e-7, 1e-12);
  EXPECT_TRUE(r.satisfied);
  // Walls: the stress of a walled axis is the force on its mobile wall over the face length.
  auto w = lattice<2>(true);
  w.cell.driver[1].control = geometry::AxisControl::stress;
  const double wall_stress = 3.0 * 1e3 * 0.01 / w.cell.h(0, 0);
  w.cell.driver[1].target_stress = 0.5 * wall_stress;
  c.reference_pressure = wall_stress;
  EXPECT_NEAR(dynamics::check_equilibrium(w, c).stress_error, 0.5, 1e-12);
}

TEST(Equilibrium, KineticEnergyPerGrainIsBoundedWhenAsked) {
  auto s = lattice<2>();
  for (std::size_t g = 0; g < s.particles.size(); ++g) s.particles.set_velocity(g, Vec<2>(1e-3, 0.0));
  dynamics::EquilibriumCriterion c;
  c.reference_pressure = kPressure2D;
  c.tolerance = 1e-9;
  dynamics::EquilibriumReport r = dynamics::check_equilibrium(s, c);
  const double per_grain = 0.5 * s.particles.mass[0] * 1e-6;
  EXPECT_NEAR(r.kinetic_energy, 9.0 * per_grain, 1e-18);
  EXPECT_TRUE(r.satisfied) << "no kinetic bound by default";
  c.kinetic_energy_per_grain = 0.99 * per_grain / kPressure2D;  // units of P a^d, a = 1
  EXPECT_FALSE(dynamics::check_equilibrium(s, c).satisfied);
  c.kinetic_energy_per_grain = 1.01 * per_grain / kPressure2D;
  EXPECT_TRUE(dynamics::check_equilibrium(s, c).satisfied);
}

TEST(Equilibrium, RejectsMissingReferencePressure) {
  auto s = lattice<2>();
  dynamics::EquilibriumCriterion c;
  EXPECT_THROW(dynamics::check_equilibrium(s, c), std::invalid_argument);
}
