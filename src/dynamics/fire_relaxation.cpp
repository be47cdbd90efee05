#include "staircase/dynamics/fire_relaxation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "staircase/dynamics/integrator.hpp"

namespace staircase::dynamics {
namespace {

// Sums over every degree of freedom in the kinetic-energy metric: the power F.v, |v|_M^2 = v.M.v
// (twice the kinetic energy) and |F|_{M^-1}^2 = F.M^-1.F. One serial pass, so that the result is
// the same for every thread count.
struct FireSums {
  double power = 0.0;
  double velocity_norm2 = 0.0;
  double force_norm2 = 0.0;
};

template <int D>
Vec<D> boundary_loads(state::System<D>& s) {
  const Vec<D> sigma = axis_stress(s);
  Vec<D> load = Vec<D>::Zero();
  for (int a = 0; a < D; ++a) {
    const auto& drv = s.cell.driver[a];
    if (drv.control == geometry::AxisControl::stress)
      load[a] = s.cell.face_area(a) * (sigma[a] - drv.target_stress);
  }
  return load;
}

template <int D>
FireSums fire_sums(const state::System<D>& s, const Vec<D>& load) {
  const auto& p = s.particles;
  FireSums out;
  for (int a = 0; a < D; ++a)
    for (std::size_t g = 0; g < p.size(); ++g) {
      out.power += p.f[a][g] * p.v[a][g];
      out.velocity_norm2 += p.mass[g] * p.v[a][g] * p.v[a][g];
      out.force_norm2 += p.f[a][g] * p.f[a][g] * p.inv_mass[g];
    }
  for (int a = 0; a < kRotationDofs<D>; ++a)
    for (std::size_t g = 0; g < p.size(); ++g) {
      out.power += p.torque[a][g] * p.w[a][g];
      out.velocity_norm2 += p.inertia[g] * p.w[a][g] * p.w[a][g];
      out.force_norm2 += p.torque[a][g] * p.torque[a][g] * p.inv_inertia[g];
    }
  for (int a = 0; a < D; ++a) {
    const auto& drv = s.cell.driver[a];
    if (drv.control != geometry::AxisControl::stress) continue;
    const double rate = s.cell.h_dot(a, a);
    out.power += load[a] * rate;
    out.velocity_norm2 += drv.mass * rate * rate;
    out.force_norm2 += load[a] * load[a] / drv.mass;
  }
  return out;
}

// v <- keep v + toward M^-1 F on every degree of freedom.
template <int D>
void mix_velocities(state::System<D>& s, const Vec<D>& load, double keep, double toward) {
  auto& p = s.particles;
  for (int a = 0; a < D; ++a)
    for (std::size_t g = 0; g < p.size(); ++g) p.v[a][g] = keep * p.v[a][g] + toward * p.f[a][g] * p.inv_mass[g];
  for (int a = 0; a < kRotationDofs<D>; ++a)
    for (std::size_t g = 0; g < p.size(); ++g)
      p.w[a][g] = keep * p.w[a][g] + toward * p.torque[a][g] * p.inv_inertia[g];
  for (int a = 0; a < D; ++a) {
    const auto& drv = s.cell.driver[a];
    if (drv.control == geometry::AxisControl::stress)
      s.cell.h_dot(a, a) = keep * s.cell.h_dot(a, a) + toward * load[a] / drv.mass;
  }
}

}  // namespace

template <int D>
FireRelaxation<D>::FireRelaxation(state::System<D>& system, const FireParameters& parameters)
    : system_(system), par_(parameters), base_time_step_(system.time_step), alpha_(parameters.alpha_start) {
  if (!(base_time_step_ > 0.0)) throw std::invalid_argument("FIRE: the system needs a positive time step");
  if (!(par_.max_time_step_factor >= 1.0)) throw std::invalid_argument("FIRE: max_time_step_factor must be >= 1");
  for (int a = 0; a < D; ++a)
    if (system.cell.driver[a].control == geometry::AxisControl::stress && !(system.cell.driver[a].mass > 0.0))
      throw std::invalid_argument("FIRE: a stress-driven axis needs a positive mass");
}

template <int D>
void FireRelaxation<D>::step() {
  auto& s = system_;
  dynamics::step(s);
  const Vec<D> load = boundary_loads(s);
  const FireSums sums = fire_sums(s, load);
  const double kinetic_before = 0.5 * sums.velocity_norm2;
  if (sums.power > 0.0) {
    // Turn the velocity towards the force, keeping its length in the kinetic-energy metric.
    const double toward = sums.force_norm2 > 0.0 ? alpha_ * std::sqrt(sums.velocity_norm2 / sums.force_norm2) : 0.0;
    const double keep = 1.0 - alpha_;
    mix_velocities(s, load, keep, toward);
    // Mixing shortens the velocity a little (it is a chord, not an arc): book what it removes,
    // |keep v + toward M^-1 F|_M^2 = keep^2 |v|^2 + 2 keep toward F.v + toward^2 |F|^2.
    const double kinetic_after = 0.5 * (keep * keep * sums.velocity_norm2 + 2.0 * keep * toward * sums.power +
                                        toward * toward * sums.force_norm2);
    s.energy.relaxation_dissipation += kinetic_before - kinetic_after;
    if (++positive_steps_ > par_.delay_steps) {
      s.time_step = std::min(s.time_step * par_.increase, par_.max_time_step_factor * base_time_step_);
      alpha_ *= par_.alpha_decay;
    }
  } else {
    // Uphill: stop everything and start the descent again, more carefully.
    mix_velocities(s, load, 0.0, 0.0);
    s.energy.relaxation_dissipation += kinetic_before;
    s.time_step = std::max(s.time_step * par_.decrease, par_.min_time_step_factor * base_time_step_);
    alpha_ = par_.alpha_start;
    positive_steps_ = 0;
    ++restarts_;
  }
}

template <int D>
void FireRelaxation<D>::finish() {
  system_.time_step = base_time_step_;
}

template class FireRelaxation<2>;
template class FireRelaxation<3>;

}  // namespace staircase::dynamics
