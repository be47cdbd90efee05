#pragma once
// Velocity Verlet (kick-drift-kick) for grain translations and rotations and for the stress-driven
// diagonal components of the cell (walls or periodic box), theory 3, 5. Forces of step n+1 use the
// half-step velocities, so the tangential spring increment -K_T v_t dt is the exact relative
// displacement of the drift. In a periodic cell grains are carried by the mean flow (x <- F x + dt v
// with F the affine map of the cell over the step) and their fluctuating velocities obey the SLLOD
// equation dv/dt = f/m - L v.
#include <cstdint>

#include "staircase/state/system.hpp"

namespace staircase::dynamics {

// Builds the neighbour list and evaluates the forces of the current state (springs not advanced);
// call once before stepping and after any change made to the state from outside the integrator.
template <int D>
void prepare(state::System<D>& system);

// Advances by one time step.
template <int D>
void step(state::System<D>& system);

// Stress measured on each axis from the last force evaluation: wall force over face area for a
// walled axis, Love-Weber stress for a periodic one (compression positive).
template <int D>
Vec<D> axis_stress(state::System<D>& system);

// Shortest contact oscillation period 2 pi sqrt(m_eff / K_N) over the lightest pair; for a
// non-linear law K_N is taken at the given overlap.
template <int D>
double shortest_contact_period(const state::System<D>& system, double overlap);

}  // namespace staircase::dynamics
