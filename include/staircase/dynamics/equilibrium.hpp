#pragma once
// The equilibrium criterion of theory 8.5, one object used by every test: each grain's net force below
// tol P a^(d-1), net torque below tol P a^d, each stress-driven axis within tol P of its target,
// and optionally the kinetic energy per grain below a bound. P is the reference pressure and a the
// largest grain diameter. Defaults: tol = 1e-5 (2D study) or 1e-4 (3D).
#include <limits>

#include "staircase/state/system.hpp"

namespace staircase::dynamics {

struct EquilibriumCriterion {
  double tolerance = 1e-5;
  double reference_pressure = 0.0;  // P [stress]
  double reference_diameter = 0.0;  // a [length]; 0: the largest grain diameter
  double kinetic_energy_per_grain = std::numeric_limits<double>::infinity();  // in units of P a^d
};

struct EquilibriumReport {
  double max_force = 0.0;     // in units of P a^(d-1)
  double max_torque = 0.0;    // in units of P a^d
  double stress_error = 0.0;  // largest |sigma_kk - target| over stress-driven axes, in units of P
  double kinetic_energy = 0.0;
  bool satisfied = false;
};

template <int D>
EquilibriumReport check_equilibrium(state::System<D>& system, const EquilibriumCriterion& criterion);

}  // namespace staircase::dynamics
