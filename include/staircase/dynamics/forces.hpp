#pragma once
// The force kernel: net forces and torques on grains from all candidate contacts (grain-grain and
// grain-wall), tangential histories updated, wall loads and dissipation recorded. Pairs are
// resolved in blocks into a scratch array (in parallel with several threads); then each grain
// gathers its pairs' forces in pair order (below 2048 pairs, one thread scatters each pair's force
// onto its two grains instead). Both add the same numbers in the same order, so a run is bit-for-bit
// identical for every thread count (docs/theory.md, section 7).
#include "staircase/state/system.hpp"

namespace staircase::dynamics {

template <int D>
void compute_forces(state::System<D>& system);

// The same with the gap closure since the last build already known (VerletList::update), so that
// the integrator passes over the grains once per step for both the rebuild test and the closure.
template <int D>
void compute_forces(state::System<D>& system, double gap_closure);

// Forces of the current state without advancing the tangential springs (a zero-length step): for
// a first evaluation or after the state was changed from outside the integrator.
template <int D>
void evaluate_forces(state::System<D>& system);

// Love-Weber stress (theory 8.1): (1/V) [sum over contacts F (x) l + sum over grains m dv (x) dv], with the
// lever from a grain's centre to the wall plane for grain-wall contacts (so that in equilibrium it
// equals the wall stresses). Compression positive. Uses the forces of the last step.
template <int D>
Mat<D> love_weber_stress(const state::System<D>& system);

// Kinetic energy of the grains (fluctuating velocities) and of the stress-driven boundary motions.
template <int D>
double grain_kinetic_energy(const state::System<D>& system);
template <int D>
double boundary_kinetic_energy(const state::System<D>& system);

// Elastic energy stored in the normal and tangential springs of the contacts of the last step.
template <int D>
double elastic_energy(const state::System<D>& system);

}  // namespace staircase::dynamics
