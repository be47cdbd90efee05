#pragma once
// FIRE relaxation (Bitzek et al., PRL 97, 170201, 2006; Guenole et al., Comp. Mat. Sci. 175, 109584,
// 2020): the DEM step of the integrator followed by an inertial quench that steers the velocities
// towards the net forces while the power F.v stays positive, stops every motion as soon as it turns
// negative, and lengthens the time step while the descent goes well. Damped dynamics relaxes the
// slow collective modes of a stiff packing in a time set by their (tiny) modal damping; FIRE
// removes their kinetic energy at every turning point instead, which brings a packing of thousands
// of grains to tol = 1e-5 in a few tens of thousands of steps rather than millions.
//
// All degrees of freedom take part in one metric of kinetic energy: grain translations
// (fluctuating velocities in a periodic cell), rotations, and the stress-driven cell components
// (walls or periodic box, with their own mass and their load A_k (sigma_kk - target)). The energy
// the quench removes is booked as EnergyLedger::relaxation_dissipation, so the ledger stays closed.
// The contact laws, friction and damping are untouched: FIRE only changes the velocities between
// steps, so it also relaxes frictional packings (as a dissipative preparation dynamics).
#include "staircase/state/system.hpp"

namespace staircase::dynamics {

struct FireParameters {
  double max_time_step_factor = 6.0;  // longest time step, in units of the base DEM time step (8 is stable
                                      // for 2D linear springs at fraction 0.02, 12 is not)
  int delay_steps = 5;                // steps of positive power before the step may grow
  double increase = 1.1;              // time step growth factor
  double decrease = 0.5;              // time step cut at a negative power
  double alpha_start = 0.1;           // initial mixing of the velocity towards the force
  double alpha_decay = 0.99;
  double min_time_step_factor = 0.02; // the step never falls below this fraction of the base
};

template <int D>
class FireRelaxation {
 public:
  // The system's current time step is the base (stable) one, restored by finish().
  FireRelaxation(state::System<D>& system, const FireParameters& parameters = {});

  // One integrator step, then the FIRE velocity update.
  void step();
  // Back to the base time step (the state is left as is).
  void finish();

  double time_step_factor() const { return system_.time_step / base_time_step_; }
  long long restarts() const { return restarts_; }

 private:
  state::System<D>& system_;
  FireParameters par_;
  double base_time_step_;
  double alpha_;
  int positive_steps_ = 0;
  long long restarts_ = 0;
};

}  // namespace staircase::dynamics
