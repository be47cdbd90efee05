#include "staircase/dynamics/equilibrium.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "staircase/dynamics/forces.hpp"
#include "staircase/dynamics/integrator.hpp"
#include "staircase/dynamics/state_guard.hpp"

namespace staircase::dynamics {

template <int D>
EquilibriumReport check_equilibrium(state::System<D>& s, const EquilibriumCriterion& c) {
  if (!(c.reference_pressure > 0.0)) throw std::invalid_argument("equilibrium: reference pressure must be > 0");
  const auto& p = s.particles;
  const double a = c.reference_diameter > 0.0 ? c.reference_diameter : 2.0 * p.largest_radius();
  const double force_unit = c.reference_pressure * std::pow(a, D - 1);
  const double torque_unit = force_unit * a;
  EquilibriumReport r;
  for (std::size_t g = 0; g < p.size(); ++g) {
    const double force = p.force(g).norm() / force_unit, torque = p.net_torque(g).norm() / torque_unit;
    // std::max would pass a NaN over: the watchdog stops the run on it instead.
    if (!std::isfinite(force) || !std::isfinite(torque))
      report_blown_grain(s, static_cast<std::uint32_t>(g), std::isfinite(force) ? "a torque that is not finite"
                                                                               : "a force that is not finite");
    r.max_force = std::max(r.max_force, force);
    r.max_torque = std::max(r.max_torque, torque);
  }
  const Vec<D> sigma = axis_stress(s);
  r.kinetic_energy = grain_kinetic_energy(s);
  if (!sigma.allFinite() || !std::isfinite(r.kinetic_energy))
    throw StateBlowUp(fmt::format("the state blew up at step {}: {} is not finite", s.steps,
                                  sigma.allFinite() ? "the kinetic energy" : "the stress on the boundaries"),
                      s.steps);
  for (int k = 0; k < D; ++k)
    if (s.cell.driver[k].control == geometry::AxisControl::stress)
      r.stress_error = std::max(r.stress_error, std::abs(sigma[k] - s.cell.driver[k].target_stress) / c.reference_pressure);
  const double ke_per_grain = p.size() ? r.kinetic_energy / static_cast<double>(p.size()) / (torque_unit) : 0.0;
  r.satisfied = r.max_force < c.tolerance && r.max_torque < c.tolerance && r.stress_error < c.tolerance &&
                ke_per_grain < c.kinetic_energy_per_grain;
  return r;
}

template EquilibriumReport check_equilibrium(state::System<2>&, const EquilibriumCriterion&);
template EquilibriumReport check_equilibrium(state::System<3>&, const EquilibriumCriterion&);

}  // namespace staircase::dynamics
