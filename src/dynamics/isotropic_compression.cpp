#include "staircase/dynamics/isotropic_compression.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "staircase/dynamics/forces.hpp"
#include "staircase/dynamics/integrator.hpp"

namespace staircase::dynamics {

template <int D>
double contacts_per_grain(const System<D>& s) {
  // A gas, even one hot enough to hold the target pressure on the walls by collisions, has far fewer than d.
  std::size_t touching = 0;
  for (double f : s.pairs.history.normal_force) touching += f > 0.0 ? 2 : 0;
  for (double f : s.wall_contacts.history.normal_force) touching += f > 0.0 ? 1 : 0;
  return static_cast<double>(touching) / static_cast<double>(s.particles.size());
}

namespace {

// The servo stage hands over to stress control when the mean stress averages this fraction of the
// target over a check interval ...
constexpr double kHandOver = 0.9;
// ... and the volume, over that interval, shrank at less than this fraction of the full servo rate:
// the packing has stopped densifying (a dense flow held at the target by its dynamic pressure has not).
constexpr double kSettledRate = 0.02;
// Weight of the newest stress in the servo's exponential average (see compress_isotropically).
constexpr double kServoSmoothing = 0.01;

template <int D>
void drive_by_stress(System<D>& s, double pressure) {
  for (int a = 0; a < D; ++a) {
    s.cell.driver[a].control = geometry::AxisControl::stress;
    s.cell.driver[a].target_stress = pressure;
  }
}

// Stress on each axis without the kinetic part: the wall stress on walled axes (walls feel contacts
// only), the contact part of the Love-Weber stress on periodic axes.
template <int D>
Vec<D> contact_stress_on_axes(System<D>& s) {
  Vec<D> sigma = axis_stress(s);
  if (s.cell.all_walled()) return sigma;
  const auto& p = s.particles;
  const double volume = s.cell.volume();
  for (int a = 0; a < D; ++a) {
    if (s.cell.walled(a)) continue;
    double kinetic = 0.0;
    for (std::size_t g = 0; g < p.size(); ++g) kinetic += p.mass[g] * p.v[a][g] * p.v[a][g];
    sigma[a] -= kinetic / volume;
  }
  return sigma;
}

template <int D>
void stop_boundaries(System<D>& s) {
  s.energy.boundary_dissipation += boundary_kinetic_energy(s);
  for (int a = 0; a < D; ++a) s.cell.h_dot(a, a) = 0.0;
}

}  // namespace

template <int D>
StageOutcome compress_isotropically(System<D>& s, const CompressionDef& def, const StageObserver<D>& observer) {
  StageOutcome out;
  EquilibriumCriterion criterion = def.equilibrium;
  criterion.reference_pressure = def.pressure;
  bool strain_driven = !def.skip_strain_driven;
  if (strain_driven) {
    for (int k = 0; k < D; ++k) {
      s.cell.driver[k].control = geometry::AxisControl::strain_rate;
      s.cell.driver[k].strain_rate = def.strain_rate;
    }
  } else {
    drive_by_stress(s, def.pressure);
  }
  const Mat<D> h_start = s.cell.h_start;
  s.cell.h_start = s.cell.h;  // strain rates are relative to the cell at the start of the stage
  prepare(s);
  const long long first_step = s.steps;
  // Stage 1, a first-order stress servo on the contact part of the stress: each axis shortens at
  // the full rate while its stress is far below the target and proportionally slower as it nears
  // it (lengthens if it overshoots), so that the gas is compressed fast and the packing jams close
  // to the target density instead of stopping far below it on a dynamic overshoot. It hands over
  // to stress control once the mean stress, averaged over a check interval, reached kHandOver P,
  // the volume has stopped shrinking and there are at least d contacts per grain: a packing near
  // its target, not a hot gas pressing on the walls. The kinetic stress is left out: a gas heated
  // by its compression (SLLOD) would otherwise hold the servo at the target by collisions alone,
  // and a monodisperse gas held so crystallizes instead of jamming.
  // The servo reads the stress through an exponential average over about 1 / kServoSmoothing steps:
  // in a periodic cell the affine map loads every contact at once, so the stress answers the rate
  // within the same step, and an unfiltered servo near a stiff packing flips its rate every step
  // (observed: 4000 beads held at 15 % of the target for millions of steps).
  Vec<D> smoothed = contact_stress_on_axes(s);
  while (strain_driven) {
    double mean_stress_sum = 0.0;
    const double volume_before = s.cell.volume();
    const double time_before = s.time;
    for (long long k = 0; k < def.check_interval; ++k) {
      step(s);
      const Vec<D> sigma = contact_stress_on_axes(s);
      smoothed += kServoSmoothing * (sigma - smoothed);
      for (int a = 0; a < D; ++a)
        s.cell.driver[a].strain_rate = def.strain_rate * std::clamp(1.0 - smoothed[a] / def.pressure, -1.0, 1.0);
      mean_stress_sum += sigma.mean();
    }
    const double volume_rate = std::abs(std::log(s.cell.volume() / volume_before)) / (s.time - time_before);
    if (contacts_per_grain(s) >= D &&
        mean_stress_sum >= kHandOver * def.pressure * static_cast<double>(def.check_interval) &&
        volume_rate <= kSettledRate * D * def.strain_rate) {
      // Hand over to stress control at the current wall velocity: no jolt. The driven wall's
      // kinetic energy becomes the boundary's own: booked as work of the driver.
      drive_by_stress(s, def.pressure);
      s.energy.boundary_work += boundary_kinetic_energy(s);
      strain_driven = false;
    }
    out.last = check_equilibrium(s, criterion);
    out.steps = s.steps - first_step;
    if (observer) observer(s, strain_driven ? "strain_driven" : "stress_driven", out.last);
    if (strain_driven && out.steps >= def.max_steps) {
      out.reason = fmt::format("step budget of {} exhausted before the packing reached the target (stress error {:.3g} P)",
                               def.max_steps, out.last.stress_error);
      s.cell.h_start = h_start;
      return out;
    }
  }
  // Stage 2: relaxation under stress control, with what is left of the budget.
  RelaxationDef relax;
  relax.method = def.relaxation;
  relax.fire = def.fire;
  relax.criterion = criterion;
  relax.max_steps = std::max(def.check_interval, def.max_steps - out.steps);
  relax.check_interval = def.check_interval;
  const RelaxationOutcome relaxed = relax_to_equilibrium<D>(s, relax, [&](System<D>& sys, const EquilibriumReport& r) {
    if (observer) observer(sys, "stress_driven", r);
  });
  out.converged = relaxed.converged;
  out.reason = relaxed.reason;
  out.steps = s.steps - first_step;
  stop_boundaries(s);
  s.cell.h_start = h_start;
  out.last = check_equilibrium(s, criterion);
  return out;
}

template <int D>
void set_friction_unloaded(System<D>& s, double friction) {
  s.contact.friction_coefficient = friction;
  for (auto* hist : {&s.pairs.history, &s.wall_contacts.history})
    for (auto& component : hist->tangential_force) std::fill(component.begin(), component.end(), 0.0);
  if (s.neighbors.builds() > 0) evaluate_forces(s);  // a gas not yet stepped has no contacts to re-evaluate
}

template StageOutcome compress_isotropically(System<2>&, const CompressionDef&, const StageObserver<2>&);
template StageOutcome compress_isotropically(System<3>&, const CompressionDef&, const StageObserver<3>&);
template void set_friction_unloaded(System<2>&, double);
template void set_friction_unloaded(System<3>&, double);
template double contacts_per_grain(const System<2>&);
template double contacts_per_grain(const System<3>&);

}  // namespace staircase::dynamics
