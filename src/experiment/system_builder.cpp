#include "staircase/experiment/system_builder.hpp"

#include <cmath>

#include <fmt/format.h>

#include "staircase/core/errors.hpp"
#include "staircase/dynamics/integrator.hpp"
#include "staircase/experiment/sample_loader.hpp"
#include "staircase/io/system_validation.hpp"
#include "staircase/prep/random_gas.hpp"

namespace staircase::experiment {

contact::ContactModel contact_model_from(const io::Config& c) {
  contact::ContactModel m;
  const int dim = c.dim();
  if (c.text("contact.law") == "linear") {
    double kn = c.real("contact.normal_stiffness");
    if (kn == 0.0) {
      kn = c.real("contact.kappa") * c.real("sample.pressure");
      if (dim == 3) kn *= c.real("sample.diameter");
    }
    m.elastic = contact::LinearSpring{kn, c.real("contact.stiffness_ratio") * kn};
  } else {
    m.elastic = contact::HertzMindlin{c.real("contact.young_modulus"), c.real("contact.poisson_ratio")};
  }
  m.friction_coefficient = c.real("contact.friction");
  m.wall_friction_coefficient = c.real("contact.wall_friction");
  m.damping_ratio = c.real("contact.damping");
  m.clip_attraction = c.boolean("contact.clip_attraction");
  return m;
}

double reference_overlap(const contact::ContactModel& model, int dim, double pressure, double diameter) {
  const double force = pressure * std::pow(diameter, dim - 1);
  const double r_eff = diameter / 4.0;
  return std::visit(
      [&](const auto& law) {
        // F_el(h) is increasing: bisection on a logarithmic bracket.
        double lo = 0.0, hi = diameter;
        if (law.normal(hi, r_eff).elastic_force < force) return hi;
        for (int it = 0; it < 200; ++it) {
          const double mid = 0.5 * (lo + hi);
          (law.normal(mid, r_eff).elastic_force < force ? lo : hi) = mid;
        }
        return hi;
      },
      model.elastic);
}

template <int D>
double largest_diameter(const state::System<D>& s) {
  return 2.0 * s.particles.largest_radius();
}

namespace {

// Masses, inertias, boundary inertia and the contact law's deflection at P, before anything is
// integrated: a density or a stiffness that overflows, or a law so soft that grains pass through
// one another at P, would only show later as a NaN state.
template <int D>
void check_plausible_scales(const io::Config& c, const state::System<D>& s) {
  const auto& p = s.particles;
  double total_mass = 0.0, total_inertia = 0.0;
  for (std::size_t g = 0; g < p.size(); ++g) {
    total_mass += p.mass[g];
    total_inertia += p.inertia[g];
  }
  if (!(std::isfinite(total_mass) && total_mass > 0.0 && std::isfinite(total_inertia) && total_inertia > 0.0))
    throw core::InputError(fmt::format("key 'sample.density' = {:.3g}: the grain masses (total {:.3g}) or moments of inertia "
                                 "(total {:.3g}) are not finite positive numbers",
                                 c.real("sample.density"), total_mass, total_inertia));
  for (int a = 0; a < D; ++a)
    if (!(std::isfinite(s.cell.driver[a].mass) && std::isfinite(s.cell.driver[a].damping)))
      throw core::InputError(fmt::format("key 'boundary.mass_factor' = {:.3g}: the boundary mass {:.3g} or damping {:.3g} is "
                                   "not finite", c.real("boundary.mass_factor"), s.cell.driver[a].mass,
                                   s.cell.driver[a].damping));
  const double a = largest_diameter(s);
  const double overlap = reference_overlap(s.contact, D, c.real("sample.pressure"), a);
  if (!(overlap <= io::kMaxReferenceOverlap * a)) {
    const bool linear = c.text("contact.law") == "linear";
    const std::string key = !linear ? "contact.young_modulus"
                            : c.real("contact.normal_stiffness") > 0.0 ? "contact.normal_stiffness"
                                                                        : "contact.kappa";
    throw core::InputError(fmt::format("key '{}' = {:.3g}: the contact law is too soft for sample.pressure = {:.3g}: a "
                                 "contact carrying P a^(d-1) would be deflected by {:.3g} a (at most {} a)",
                                 key, c.real(key), c.real("sample.pressure"), overlap / a, io::kMaxReferenceOverlap));
  }
}

}  // namespace

template <int D>
state::System<D> build_system(const io::Config& c) {
  state::System<D> s;
  const std::string& from = c.text("sample.from");
  if (from.empty()) {
    prep::GasDef gas;
    gas.grains = static_cast<std::size_t>(c.integer("sample.n"));
    gas.largest_diameter = c.real("sample.diameter");
    gas.diameter_ratio = c.real("sample.diameter_ratio");
    gas.density = c.real("sample.density");
    gas.solid_fraction = c.real("sample.gas_fraction");
    gas.periodic = c.text("sample.boundary") == "periodic";
    gas.seed = static_cast<std::uint64_t>(c.integer("sample.seed"));
    prep::place_random_gas<D>(gas, s);
    s.contact = contact_model_from(c);
  } else {
    load_sample_into<D>(from, c, s);
  }
  const double pressure = c.real("sample.pressure");
  s.neighbors.skin = c.real("integration.skin") * largest_diameter(s);
  // The state as a whole (grains inside the walls, cell wide enough...), before anything uses it.
  io::validate_system(s, from.empty() ? std::string("the generated sample") : fmt::format("sample.from = \"{}\"", from));
  set_boundary_inertia(s, c.real("boundary.mass_factor"), c.real("boundary.damping_ratio"), pressure);
  check_plausible_scales(c, s);
  // Non-linear laws stiffen with overlap: take the period at three typical deflections.
  const double period =
      dynamics::shortest_contact_period(s, 3.0 * reference_overlap(s.contact, D, pressure, largest_diameter(s)));
  if (!(std::isfinite(period) && period > 0.0))
    throw core::InputError(fmt::format("key 'sample.density' = {:.3g}: with this contact law the shortest contact period is "
                                 "{:.3g}, not a finite positive time", c.real("sample.density"), period));
  const bool given = c.real("integration.time_step") > 0.0;
  s.time_step = given ? c.real("integration.time_step") : c.real("integration.time_step_fraction") * period;
  const std::string step_key = given ? "integration.time_step" : "integration.time_step_fraction";
  if (!(s.time_step <= io::kMaxTimeStepFraction * period))
    throw core::InputError(fmt::format("key '{}' = {:.3g}: the time step {:.3g} is {:.3g} of the shortest contact period "
                                 "{:.3g}, beyond the {} that the integration stays stable at",
                                 step_key, c.real(step_key), s.time_step, s.time_step / period, period,
                                 io::kMaxTimeStepFraction));
  const double fire_factor = c.real("test.fire_time_step_factor");
  if (!(fire_factor * s.time_step <= io::kMaxFireTimeStepFraction * period))
    throw core::InputError(fmt::format("key 'test.fire_time_step_factor' = {:.3g}: FIRE's longest step would be {:.3g} of the "
                                 "shortest contact period, beyond {} (with {} = {:.3g})",
                                 fire_factor, fire_factor * s.time_step / period, io::kMaxFireTimeStepFraction, step_key,
                                 c.real(step_key)));
  return s;
}

template <int D>
void set_boundary_inertia(state::System<D>& s, double mass_factor, double damping_ratio, double pressure) {
  const double n = static_cast<double>(s.particles.size());
  double total_mass = 0.0;
  for (double m : s.particles.mass) total_mass += m;
  const double layer_mass = total_mass / n * std::pow(n, (D - 1.0) / D);
  for (int k = 0; k < D; ++k) s.cell.driver[k].mass = mass_factor * layer_mass;
  set_boundary_damping(s, damping_ratio, pressure);
}

template <int D>
void set_boundary_damping(state::System<D>& s, double damping_ratio, double pressure) {
  const double n = static_cast<double>(s.particles.size());
  const double a = largest_diameter(s);
  const double h_ref = reference_overlap(s.contact, D, pressure, a);
  const double k_n = std::visit([&](const auto& law) { return law.normal(h_ref, a / 4.0).normal_stiffness; },
                                s.contact.elastic);
  const double k_sample = k_n * std::pow(n, (D - 2.0) / D);
  for (int k = 0; k < D; ++k) s.cell.driver[k].damping = 2.0 * damping_ratio * std::sqrt(s.cell.driver[k].mass * k_sample);
}

template void set_boundary_inertia(state::System<2>&, double, double, double);
template void set_boundary_inertia(state::System<3>&, double, double, double);
template void set_boundary_damping(state::System<2>&, double, double);
template void set_boundary_damping(state::System<3>&, double, double);
template <int D>
double mean_grain_mass(const state::System<D>& s) {
  double m = 0.0;
  for (double x : s.particles.mass) m += x;
  return m / static_cast<double>(s.particles.size());
}

template double mean_grain_mass(const state::System<2>&);
template double mean_grain_mass(const state::System<3>&);
template state::System<2> build_system(const io::Config&);
template state::System<3> build_system(const io::Config&);
template double largest_diameter(const state::System<2>&);
template double largest_diameter(const state::System<3>&);

}  // namespace staircase::experiment
