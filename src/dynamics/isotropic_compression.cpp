#include "staircase/dynamics/isotropic_compression.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <variant>

#include <fmt/format.h>

#include "staircase/dynamics/forces.hpp"
#include "staircase/dynamics/integrator.hpp"

namespace staircase::dynamics {

template <int D>
double contacts_per_grain(const state::System<D>& s) {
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
void drive_by_stress(state::System<D>& s, double pressure) {
  for (int a = 0; a < D; ++a) {
    s.cell.driver[a].control = geometry::AxisControl::stress;
    s.cell.driver[a].target_stress = pressure;
  }
}

// Stress on each axis without the kinetic part: the wall stress on walled axes (walls feel contacts
// only), the contact part of the Love-Weber stress on periodic axes.
template <int D>
Vec<D> contact_stress_on_axes(state::System<D>& s) {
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
void stop_boundaries(state::System<D>& s) {
  s.energy.boundary_dissipation += boundary_kinetic_energy(s);
  for (int a = 0; a < D; ++a) s.cell.h_dot(a, a) = 0.0;
}

// Moves every grain along each strain-driven walled axis by the homothety that the coming step
// applies to the cell (walls at 0 and at L): x_a -> x_a (1 - dt rate_a H0_aa / L_a). The work is
// booked by the step as that of the walls, as for an affine cell step (strain_affinely).
template <int D>
void follow_the_walls(state::System<D>& s) {
  for (int a = 0; a < D; ++a) {
    const auto& drv = s.cell.driver[a];
    if (!s.cell.walled(a) || drv.control != geometry::AxisControl::strain_rate) continue;
    const double factor = 1.0 - s.time_step * drv.strain_rate * s.cell.h_start(a, a) / s.cell.h(a, a);
    for (double& x : s.particles.x[a]) x *= factor;
  }
}

// Bounds of the cell-step loop (PressureControl::cell_steps). The grains are relaxed, between cell
// steps, to a tolerance that follows the stress error (kInnerFraction of it, within
// [test tolerance, kLooseInner]): a coarse minimum is enough to measure a stress far from the
// target, and the last minimizations are done at the test's tolerance.
constexpr double kInnerFraction = 0.1;
constexpr double kLooseInner = 1e-3;
// The response is split into a mean part (mean stress against volume) and a deviatoric part
// (stress deviations against strain deviations), each with a stiffness taken as a fraction of the
// affine one and corrected by a secant after each step. First guesses and bounds of the fractions:
// near jamming the relaxed bulk stiffness of frictionless disks is about 0.6 of the affine one,
// their shear stiffness a few hundredths of it, vanishing at jamming.
constexpr double kFirstBulkFraction = 0.6;
constexpr double kMinBulkFraction = 0.1;
constexpr double kMaxBulkFraction = 1.5;
constexpr double kFirstShearFraction = 0.05;
constexpr double kMinShearFraction = 1e-2;
constexpr double kMaxShearFraction = 1.5;
// A secant is taken only from a step whose predicted stress change exceeds this many times the
// stress resolution of the relaxation that followed it (its force tolerance, in units of P).
constexpr double kSecantSignal = 3.0;
// Below this fraction of the target the packing is treated as not yet jammed (its contacts do not
// tell its stiffness at P), and its compression steps grow by 2 up to kMaxOvershoot times the
// step that would bring an isostatic network at P to the target.
constexpr double kJammedFraction = 0.3;
constexpr double kMaxOvershoot = 16.0;
// A deviatoric step is cut to one whose affine stress change is at most this many P: a shear
// secant measured through the relaxation's noise can be far too soft, and a step by it shears the
// packing apart (observed on 3025 disks: the stresses fell to 2 % of P).
constexpr double kMaxAffineShearStep = 0.2;
// Cell steps stall where the packing, jammed, keeps a stress anisotropy that shear steps do not
// remove (rearrangements restore it, or unjam the packing): after this many jammed steps without
// a stress error below kStallProgress times the smallest so far, the stage is finished by the
// stress-driven boundaries, from a state already at rest near P.
constexpr int kStallSteps = 25;
constexpr double kStallProgress = 0.7;
constexpr const char* kStalled = "cell steps stalled";

// Stiffness of a contact at the overlap where it carries P a^(d-1): the scale of the bulk
// stiffness of a packing at P whatever its contacts now (an unjammed one has none).
template <int D>
double reference_contact_stiffness(const state::System<D>& s, double pressure) {
  const double a = 2.0 * s.particles.largest_radius();
  const double force = pressure * std::pow(a, D - 1);
  return std::visit(
      [&](const auto& law) {
        double lo = 0.0, hi = a;  // F_el(h) increases: bisection
        for (int it = 0; it < 200 && law.normal(hi, a / 4.0).elastic_force >= force; ++it) {
          const double mid = 0.5 * (lo + hi);
          (law.normal(mid, a / 4.0).elastic_force < force ? lo : hi) = mid;
        }
        return law.normal(hi, a / 4.0).normal_stiffness;
      },
      s.contact.elastic);
}

// Strains the cell and every grain affinely, e_a along axis a (extension positive): the grains
// keep their place relative to the boundaries, so that only the non-affine part of the response
// is left to the relaxation. The work of the boundaries is booked with the stresses before and
// after (trapezoid, as for a strain-driven step).
template <int D>
void strain_affinely(state::System<D>& s, const Vec<D>& strain) {
  const Vec<D> sigma_before = axis_stress(s);
  Vec<D> area_before, length_before;
  for (int a = 0; a < D; ++a) {
    area_before[a] = s.cell.face_area(a);
    length_before[a] = s.cell.h(a, a);
  }
  auto& p = s.particles;
  for (int a = 0; a < D; ++a) {
    const double factor = 1.0 + strain[a];
    for (double& x : p.x[a]) x *= factor;
    s.cell.h.row(a) *= factor;
  }
  prepare(s);
  const Vec<D> sigma_after = axis_stress(s);
  for (int a = 0; a < D; ++a) {
    const double area = 0.5 * (area_before[a] + s.cell.face_area(a));
    s.energy.boundary_work -= 0.5 * (sigma_before[a] + sigma_after[a]) * area * (s.cell.h(a, a) - length_before[a]);
  }
}

// Stage 2 by cell steps: relax at a fixed cell, strain the cell by the stress error times the
// compliance estimate, repeat until the stresses are within tolerance at the test's tolerance.
template <int D>
RelaxationOutcome relax_by_cell_steps(state::System<D>& s, const CompressionDef& def, const EquilibriumCriterion& criterion,
                                      long long budget, const CheckObserver<D>& observer) {
  // Hold the cell: the boundaries stop (their kinetic energy dissipated) and are strain-driven at
  // zero rate between the steps.
  stop_boundaries(s);
  for (int a = 0; a < D; ++a) {
    s.cell.driver[a].control = geometry::AxisControl::strain_rate;
    s.cell.driver[a].strain_rate = 0.0;
  }
  prepare(s);
  const double pressure = def.pressure;
  const double tol = criterion.tolerance;
  // Bulk stiffness dp/de_v of an isostatic network (d contacts per grain) of contacts at P: the
  // scale used while the packing carries less than the target (or nothing at all).
  double mean_length2 = 0.0;
  for (double r : s.particles.radius) mean_length2 += 4.0 * r * r;
  mean_length2 /= static_cast<double>(s.particles.size());
  const double jammed_bulk = static_cast<double>(s.particles.size()) * reference_contact_stiffness(s, pressure) *
                             mean_length2 / (D * s.cell.volume());
  auto stress_error = [&](const Vec<D>& sigma) { return (sigma.array() - pressure).abs().maxCoeff() / pressure; };
  double bulk_fraction = kFirstBulkFraction, shear_fraction = kFirstShearFraction;
  double inner = std::clamp(kInnerFraction * stress_error(axis_stress(s)), tol, kLooseInner);
  bool have_step = false;
  double mean_at_step = 0.0, mean_predicted = 0.0;
  Vec<D> deviation_at_step = Vec<D>::Zero(), deviation_predicted = Vec<D>::Zero();
  double bulk_used = 0.0, shear_used = 0.0, growth = 0.5;
  double inner_at_step = inner;
  RelaxationOutcome out;
  const long long first_step = s.steps;
  double best_error = std::numeric_limits<double>::infinity();
  int since_best = 0;
  while (true) {
    RelaxationDef relax;
    relax.method = def.relaxation;
    relax.fire = def.fire;
    relax.criterion = criterion;
    relax.criterion.tolerance = inner;
    relax.max_steps = std::max(1LL, budget - (s.steps - first_step));
    relax.check_interval = def.check_interval;
    const RelaxationOutcome relaxed = relax_to_equilibrium<D>(s, relax, observer);
    out.steps = s.steps - first_step;
    out.last = relaxed.last;
    out.peak_kinetic_energy = std::max(out.peak_kinetic_energy, relaxed.peak_kinetic_energy);
    if (!relaxed.converged) {
      out.reason = relaxed.reason;
      return out;
    }
    const Vec<D> sigma = axis_stress(s);
    const double error = stress_error(sigma);
    const double mean = sigma.mean();
    const Vec<D> deviation = sigma.array() - mean;
    const Mat<D> affine = affine_axis_stiffness(s);
    const double affine_bulk = affine.sum() / (D * D);
    // Deviatoric affine stiffness: the response of the deviations to a unit deviatoric strain.
    const double affine_shear = (affine.trace() - affine.sum() / D) / std::max(1, D - 1);
    if (have_step) {
      const double resolution = kSecantSignal * inner_at_step * pressure;
      if (std::abs(mean_predicted) > resolution && mean >= kJammedFraction * pressure) {
        const double ratio = (mean - mean_at_step) / mean_predicted;
        if (std::isfinite(ratio) && affine_bulk > 0.0)
          bulk_fraction = std::clamp(ratio * bulk_used / affine_bulk, kMinBulkFraction, kMaxBulkFraction);
      }
      if (deviation_predicted.norm() > resolution && mean >= kJammedFraction * pressure) {
        const double ratio = (deviation - deviation_at_step).dot(deviation_predicted) / deviation_predicted.squaredNorm();
        if (std::isfinite(ratio) && affine_shear > 0.0)
          shear_fraction = std::clamp(ratio * shear_used / affine_shear, kMinShearFraction, kMaxShearFraction);
      }
    }
    have_step = false;
    if (mean >= kJammedFraction * pressure) {
      if (error < kStallProgress * best_error) {
        best_error = error;
        since_best = 0;
      } else if (++since_best >= kStallSteps && error >= tol) {
        out.reason = kStalled;
        return out;
      }
    }
    if (error < tol) {
      if (inner <= tol) {
        out.converged = true;
        out.reason = "equilibrium";
        return out;
      }
      inner = tol;  // the stress is there: finish the minimization at the test's tolerance
      continue;
    }
    if (out.steps >= budget) {
      out.reason = fmt::format("step budget of {} exhausted before equilibrium (max force {:.3g} P a^(d-1), max torque "
                               "{:.3g} P a^d, stress error {:.3g} P)",
                               budget, out.last.max_force, out.last.max_torque, error);
      return out;
    }
    Vec<D> strain;
    double shear_scale = 1.0;
    if (mean < kJammedFraction * pressure) {
      // Barely or not jammed: the contacts say nothing of the stiffness at P. Compress by the
      // strain that would bring an isostatic network at P from this stress to P, growing while
      // the packing stays loose (the distance to jamming is unknown), within kMaxOvershoot P.
      growth = std::min(2.0 * growth, kMaxOvershoot);
      strain = Vec<D>::Constant(-growth * (pressure - mean) / (kFirstBulkFraction * jammed_bulk) / D);
      bulk_used = 0.0;
      shear_used = 0.0;
    } else {
      growth = 0.5;
      bulk_used = bulk_fraction * affine_bulk;
      shear_used = shear_fraction * affine_shear;
      strain = Vec<D>::Constant((mean - pressure) / bulk_used / D);
      if (shear_used > 0.0) {
        shear_scale = std::min(1.0, kMaxAffineShearStep * pressure * shear_used / (affine_shear * deviation.norm()));
        strain += shear_scale * deviation / shear_used;
      }
    }
    strain_affinely(s, strain);
    mean_at_step = mean;
    deviation_at_step = deviation;
    mean_predicted = bulk_used > 0.0 ? pressure - mean : 0.0;
    deviation_predicted = shear_used > 0.0 ? Vec<D>(-shear_scale * deviation) : Vec<D>::Zero();
    have_step = bulk_used > 0.0;
    inner = std::clamp(kInnerFraction * error, tol, kLooseInner);
    inner_at_step = inner;
  }
}

}  // namespace

template <int D>
Mat<D> affine_axis_stiffness(const state::System<D>& s) {
  const auto& p = s.particles;
  Mat<D> k = Mat<D>::Zero();
  std::visit(
      [&](const auto& law) {
        for (std::size_t c = 0; c < s.pairs.size(); ++c) {
          if (!(s.pairs.history.normal_force[c] > 0.0)) continue;
          const std::uint32_t i = s.pairs.i[c], j = s.pairs.j[c];
          const Vec<D> l = p.position(j) - p.position(i) + s.cell.h * s.pairs.image_vector(c);
          const double ri = p.radius[i], rj = p.radius[j], length = l.norm();
          const double stiffness = law.normal(ri + rj - length, ri * rj / (ri + rj)).normal_stiffness;
          const Vec<D> l2 = l.cwiseProduct(l);
          k += (stiffness / (length * length)) * l2 * l2.transpose();
        }
        for (std::size_t c = 0; c < s.wall_contacts.size(); ++c) {
          if (!(s.wall_contacts.history.normal_force[c] > 0.0)) continue;
          const std::uint32_t g = s.wall_contacts.particle[c];
          const int axis = s.wall_contacts.wall[c] / 2;
          const double gap = s.wall_contacts.wall[c] % 2 == 1 ? s.cell.h(axis, axis) - p.x[axis][g] : p.x[axis][g];
          k(axis, axis) += law.normal(p.radius[g] - gap, p.radius[g]).normal_stiffness * gap * gap;
        }
      },
      s.contact.elastic);
  return k / s.cell.volume();
}

template <int D>
StageOutcome compress_isotropically(state::System<D>& s, const CompressionDef& def, const StageObserver<D>& observer) {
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
  // With cell steps, the grains follow the walls homothetically while the servo compresses: the
  // gas is squeezed evenly instead of by the walls alone, whose speed grows with the cell (sqrt(N)
  // in 2D) and whose pushing heats a dense layer ahead of them, so that its collisions held the
  // servo near P for a quarter of a million steps on 4900 disks. Periodic axes are affine already.
  const bool homothetic = def.pressure_control == PressureControl::cell_steps && s.cell.any_walls();
  Vec<D> smoothed = contact_stress_on_axes(s);
  while (strain_driven) {
    double mean_stress_sum = 0.0;
    const double volume_before = s.cell.volume();
    const double time_before = s.time;
    const long long chunk = std::clamp(def.max_steps - (s.steps - first_step), 1LL, def.check_interval);
    for (long long k = 0; k < chunk; ++k) {
      if (homothetic) follow_the_walls(s);
      step(s);
      const Vec<D> sigma = contact_stress_on_axes(s);
      smoothed += kServoSmoothing * (sigma - smoothed);
      for (int a = 0; a < D; ++a)
        s.cell.driver[a].strain_rate = def.strain_rate * std::clamp(1.0 - smoothed[a] / def.pressure, -1.0, 1.0);
      mean_stress_sum += sigma.mean();
    }
    const double volume_rate = std::abs(std::log(s.cell.volume() / volume_before)) / (s.time - time_before);
    if (contacts_per_grain(s) >= D &&
        mean_stress_sum >= kHandOver * def.pressure * static_cast<double>(chunk) &&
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
  // Stage 2: relaxation at the target pressure, with what is left of the budget.
  if (def.pressure_control == PressureControl::cell_steps) {
    const RelaxationOutcome relaxed = relax_by_cell_steps<D>(
        s, def, criterion, std::max(1LL, def.max_steps - out.steps),
        [&](state::System<D>& sys, const EquilibriumReport& r) {
          if (observer) observer(sys, "cell_steps", r);
        });
    drive_by_stress(s, def.pressure);  // at rest, stress-driven at P, as the other route leaves it
    if (relaxed.reason != kStalled) {
      out.converged = relaxed.converged;
      out.reason = relaxed.reason;
      out.steps = s.steps - first_step;
      s.cell.h_start = h_start;
      out.last = check_equilibrium(s, criterion);
      return out;
    }
    out.steps = s.steps - first_step;
  }
  RelaxationDef relax;
  relax.method = def.relaxation;
  relax.fire = def.fire;
  relax.criterion = criterion;
  relax.max_steps = std::max(1LL, def.max_steps - out.steps);
  relax.check_interval = def.check_interval;
  const RelaxationOutcome relaxed = relax_to_equilibrium<D>(s, relax, [&](state::System<D>& sys, const EquilibriumReport& r) {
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
void set_friction_unloaded(state::System<D>& s, double friction) {
  s.contact.friction_coefficient = friction;
  for (auto* hist : {&s.pairs.history, &s.wall_contacts.history})
    for (auto& component : hist->tangential_force) std::fill(component.begin(), component.end(), 0.0);
  if (s.neighbors.builds() > 0) evaluate_forces(s);  // a gas not yet stepped has no contacts to re-evaluate
}

template StageOutcome compress_isotropically(state::System<2>&, const CompressionDef&, const StageObserver<2>&);
template StageOutcome compress_isotropically(state::System<3>&, const CompressionDef&, const StageObserver<3>&);
template void set_friction_unloaded(state::System<2>&, double);
template void set_friction_unloaded(state::System<3>&, double);
template Mat<2> affine_axis_stiffness(const state::System<2>&);
template Mat<3> affine_axis_stiffness(const state::System<3>&);
template double contacts_per_grain(const state::System<2>&);
template double contacts_per_grain(const state::System<3>&);

}  // namespace staircase::dynamics
