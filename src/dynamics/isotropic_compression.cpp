#include "staircase/dynamics/isotropic_compression.hpp"

#include <algorithm>
#include <limits>

#include <fmt/format.h>

#include "staircase/dynamics/forces.hpp"
#include "staircase/dynamics/integrator.hpp"

namespace staircase::dynamics {

// Contacts per grain carrying force (walls counted once): a gas, even one hot enough to hold the
// target pressure on the walls by collisions, has far fewer than d.
template <int D>
double contacts_per_grain(const System<D>& s) {
  std::size_t touching = 0;
  for (double f : s.pairs.history.normal_force) touching += f > 0.0 ? 2 : 0;
  for (double f : s.wall_contacts.history.normal_force) touching += f > 0.0 ? 1 : 0;
  return static_cast<double>(touching) / static_cast<double>(s.particles.size());
}

template <int D>
CompressionOutcome compress_isotropically(System<D>& s, const CompressionDef& def, const CompressionObserver<D>& observer) {
  CompressionOutcome out;
  s.contact.friction_coefficient = def.friction_during;
  for (int k = 0; k < D; ++k) {
    s.cell.driver[k].control = geometry::AxisControl::strain_rate;
    s.cell.driver[k].strain_rate = def.strain_rate;
  }
  s.cell.h_start = s.cell.h;
  prepare(s);
  CompressionStage stage = CompressionStage::strain_driven;
  EquilibriumCriterion criterion = def.equilibrium;
  criterion.reference_pressure = def.pressure;
  const long long first_step = s.steps;
  while (true) {
    // Stage 1 ends when the mean stress stayed above the target over a whole check interval and the
    // grains have at least d contacts each on average: a jammed packing under compression, not the
    // spike of a wall hitting a few grains of the gas, nor a hot gas pressing on the walls.
    double lowest_mean_stress = std::numeric_limits<double>::infinity();
    for (long long k = 0; k < def.check_interval; ++k) {
      step(s);
      if (stage == CompressionStage::strain_driven)
        lowest_mean_stress = std::min(lowest_mean_stress, axis_stress(s).mean());
    }
    if (stage == CompressionStage::strain_driven && lowest_mean_stress >= def.pressure &&
        contacts_per_grain(s) >= D) {
      // Hand over to stress control at the current wall velocity: no jolt. The driven wall's
      // kinetic energy becomes the boundary's own: booked as work of the driver.
      for (int a = 0; a < D; ++a) {
        s.cell.driver[a].control = geometry::AxisControl::stress;
        s.cell.driver[a].target_stress = def.pressure;
      }
      s.energy.boundary_work += boundary_kinetic_energy(s);
      stage = CompressionStage::stress_driven;
    }
    out.last = check_equilibrium(s, criterion);
    if (observer) observer(s, stage, out.last);
    if (stage == CompressionStage::stress_driven && out.last.satisfied) {
      out.converged = true;
      out.reason = "equilibrium";
      break;
    }
    if (s.steps - first_step >= def.max_steps) {
      out.reason = fmt::format("step budget of {} exhausted before equilibrium (max force {:.3g} P a^(d-1), max torque "
                               "{:.3g} P a^d, stress error {:.3g} P)",
                               def.max_steps, out.last.max_force, out.last.max_torque, out.last.stress_error);
      break;
    }
  }
  // Friction of the test, with all tangential springs unloaded (SPEC 5).
  s.contact.friction_coefficient = def.friction_after;
  for (auto* hist : {&s.pairs.history, &s.wall_contacts.history})
    for (auto& component : hist->tangential_force) std::fill(component.begin(), component.end(), 0.0);
  s.energy.boundary_dissipation += boundary_kinetic_energy(s);  // the boundaries are stopped
  for (int a = 0; a < D; ++a) s.cell.h_dot(a, a) = 0.0;
  evaluate_forces(s);
  out.last = check_equilibrium(s, criterion);
  if (out.converged && !out.last.satisfied) {
    out.converged = false;
    out.reason = "equilibrium lost when friction was set";
  }
  if (observer) observer(s, CompressionStage::done, out.last);
  return out;
}

template CompressionOutcome compress_isotropically(System<2>&, const CompressionDef&, const CompressionObserver<2>&);
template CompressionOutcome compress_isotropically(System<3>&, const CompressionDef&, const CompressionObserver<3>&);

}  // namespace staircase::dynamics
