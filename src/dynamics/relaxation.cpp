#include "staircase/dynamics/relaxation.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "staircase/dynamics/forces.hpp"
#include "staircase/dynamics/integrator.hpp"

namespace staircase::dynamics {
template <int D>
void stop_motion(state::System<D>& s) {
  auto& p = s.particles;
  s.energy.relaxation_dissipation += grain_kinetic_energy(s) + boundary_kinetic_energy(s);
  for (auto& component : p.v) std::fill(component.begin(), component.end(), 0.0);
  for (auto& component : p.w) std::fill(component.begin(), component.end(), 0.0);
  for (int a = 0; a < D; ++a)
    if (s.cell.driver[a].control == geometry::AxisControl::stress) s.cell.h_dot(a, a) = 0.0;
  evaluate_forces(s);
}

template <int D>
RelaxationOutcome relax_to_equilibrium(state::System<D>& s, const RelaxationDef& def, const CheckObserver<D>& observer) {
  RelaxationOutcome out;
  FireRelaxation<D> fire(s, def.fire);
  const long long first_step = s.steps;
  while (true) {
    // The last check comes at the budget exactly, however long the check interval.
    const long long chunk = std::clamp(def.max_steps - (s.steps - first_step), 1LL, def.check_interval);
    for (long long k = 0; k < chunk; ++k) {
      if (def.method == Relaxation::fire) fire.step();
      else step(s);
      if (k % kKineticSamplingSteps == 0) out.peak_kinetic_energy = std::max(out.peak_kinetic_energy, grain_kinetic_energy(s));
    }
    out.last = check_equilibrium(s, def.criterion);
    if (out.last.satisfied) {
      stop_motion(s);
      out.last = check_equilibrium(s, def.criterion);
    }
    out.steps = s.steps - first_step;
    if (observer) observer(s, out.last);
    if (out.last.satisfied) {
      out.converged = true;
      out.reason = "equilibrium";
      break;
    }
    if (out.steps >= def.max_steps) {
      out.reason = fmt::format("step budget of {} exhausted before equilibrium (max force {:.3g} P a^(d-1), max torque "
                               "{:.3g} P a^d, stress error {:.3g} P)",
                               def.max_steps, out.last.max_force, out.last.max_torque, out.last.stress_error);
      break;
    }
  }
  fire.finish();
  return out;
}

template RelaxationOutcome relax_to_equilibrium(state::System<2>&, const RelaxationDef&, const CheckObserver<2>&);
template RelaxationOutcome relax_to_equilibrium(state::System<3>&, const RelaxationDef&, const CheckObserver<3>&);
template void stop_motion(state::System<2>&);
template void stop_motion(state::System<3>&);

}  // namespace staircase::dynamics
