#pragma once
// Isotropic compression to a target pressure, the loading program that turns a gas into a packing
// (SPEC 5). Stage 1 shrinks every axis at a constant strain rate until the mean stress on the
// axes has stayed above the target for a whole check interval with at least d contacts per grain
// (a jammed packing, not a gas); stage 2 drives every axis towards the target stress (walls or cell with
// their own mass and damping) and relaxes the packing, by FIRE or by the plain damped dynamics,
// until the equilibrium criterion holds or the step budget is spent. A packing that is already
// dense (a saved sample brought to another pressure) may skip stage 1.
#include <functional>
#include <string>
#include <string_view>

#include "staircase/dynamics/equilibrium.hpp"
#include "staircase/dynamics/relaxation.hpp"
#include "staircase/dynamics/system.hpp"

namespace staircase::dynamics {

struct CompressionDef {
  double pressure = 0.0;             // target P, compression positive
  double strain_rate = 0.0;          // full rate of the stage-1 servo [1/time]
  bool skip_strain_driven = false;   // start under stress control (the sample is already a packing)
  Relaxation relaxation = Relaxation::fire;
  FireParameters fire;
  EquilibriumCriterion equilibrium;  // reference_pressure is set to pressure
  long long max_steps = 0;           // budget of the whole compression
  long long check_interval = 200;
};

struct StageOutcome {
  bool converged = false;
  std::string reason;  // "equilibrium" or why it stopped
  EquilibriumReport last;
  long long steps = 0;
};

// Called every check interval (and at the end of a stage) with the stage name and the last check.
template <int D>
using StageObserver = std::function<void(System<D>&, std::string_view stage, const EquilibriumReport&)>;

// Compresses with the friction currently set in system.contact; the boundaries end at rest
// (their kinetic energy booked as boundary dissipation), stress-driven at the target.
template <int D>
StageOutcome compress_isotropically(System<D>& system, const CompressionDef& def, const StageObserver<D>& observer = {});

// Sets the friction coefficient with every tangential spring unloaded (SPEC 5) and re-evaluates the forces.
template <int D>
void set_friction_unloaded(System<D>& system, double friction);

// Contacts per grain carrying force (walls counted once).
template <int D>
double contacts_per_grain(const System<D>& system);

}  // namespace staircase::dynamics
