#pragma once
// Relaxation to equilibrium with the boundaries as they are driven (typically stress-driven at
// their targets): steps by FIRE or by the plain damped dynamics, checks the equilibrium criterion
// every check interval, and when it passes stops every motion, re-evaluates the forces and checks
// again (equilibrium is a property of the state at rest, not of one hidden by viscous forces).
// Used by every stage that ends in equilibrium: the compressions of the preparation, pressure
// changes, each load increment of a stress-controlled test.
#include <functional>
#include <string>

#include "staircase/dynamics/equilibrium.hpp"
#include "staircase/dynamics/fire_relaxation.hpp"
#include "staircase/state/system.hpp"

namespace staircase::dynamics {

enum class Relaxation { fire, dynamics };

// Peak kinetic energies are sampled every this many steps (a pass over the grains each time).
inline constexpr long long kKineticSamplingSteps = 10;

struct RelaxationDef {
  Relaxation method = Relaxation::fire;
  FireParameters fire;
  EquilibriumCriterion criterion;  // reference_pressure must be set
  long long max_steps = 0;         // budget
  long long check_interval = 200;
};

struct RelaxationOutcome {
  bool converged = false;
  std::string reason;  // "equilibrium" or the spent budget with the residuals
  EquilibriumReport last;
  long long steps = 0;
  double peak_kinetic_energy = 0.0;  // of the grains, sampled every few steps
};

template <int D>
using CheckObserver = std::function<void(state::System<D>&, const EquilibriumReport&)>;

template <int D>
RelaxationOutcome relax_to_equilibrium(state::System<D>& system, const RelaxationDef& def, const CheckObserver<D>& observer = {});

// Grains and stress-driven boundaries brought to rest (their kinetic energy booked as
// relaxation_dissipation), forces re-evaluated without advancing the springs.
template <int D>
void stop_motion(state::System<D>& system);

}  // namespace staircase::dynamics
