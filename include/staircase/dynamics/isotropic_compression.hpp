#pragma once
// Isotropic compression to a target pressure, the loading program that turns a gas into a packing
// (theory 9.1). Stage 1 shrinks every axis at a constant strain rate until the mean stress on the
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
#include "staircase/state/system.hpp"

namespace staircase::dynamics {

// How stage 2 holds the target pressure.
enum class PressureControl {
  // The boundaries obey their equation of motion towards the target stress and are relaxed with
  // the grains (FIRE or damped dynamics).
  boundaries,
  // The cell is held fixed while the grains relax (FIRE or damped dynamics), then strained
  // affinely, grains with it, by the stress error times a compliance estimate; repeated until the
  // axis stresses are within tolerance of the target with the grains in equilibrium. Nothing can
  // pump the work of the pressure into the grains, so a frictionless packing stops rearranging.
  cell_steps,
};

struct CompressionDef {
  double pressure = 0.0;             // target P, compression positive
  double strain_rate = 0.0;          // full rate of the stage-1 servo [1/time]
  bool skip_strain_driven = false;   // start under stress control (the sample is already a packing)
  Relaxation relaxation = Relaxation::fire;
  PressureControl pressure_control = PressureControl::boundaries;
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
using StageObserver = std::function<void(state::System<D>&, std::string_view stage, const EquilibriumReport&)>;

// Compresses with the friction currently set in system.contact; the boundaries end at rest
// (their kinetic energy booked as boundary dissipation), stress-driven at the target.
template <int D>
StageOutcome compress_isotropically(state::System<D>& system, const CompressionDef& def, const StageObserver<D>& observer = {});

// Sets the friction coefficient with every tangential spring unloaded (theory 9.4) and re-evaluates the forces.
template <int D>
void set_friction_unloaded(state::System<D>& system, double friction);

// Affine stiffness of the contact springs on the axes: K_ab = d sigma_aa / d e_b for an affine
// extension e_b of axis b (grains and boundaries together), without the order-P geometric terms.
template <int D>
Mat<D> affine_axis_stiffness(const state::System<D>& system);

// Contacts per grain carrying force (walls counted once).
template <int D>
double contacts_per_grain(const state::System<D>& system);

}  // namespace staircase::dynamics
