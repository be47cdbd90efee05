#include "staircase/dynamics/integrator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <fmt/format.h>

#include "staircase/dynamics/forces.hpp"
#include "staircase/dynamics/state_guard.hpp"

namespace staircase::dynamics {
namespace {

template <int D>
Vec<D> boundary_acceleration(const state::System<D>& s, const Vec<D>& measured) {
  Vec<D> acc = Vec<D>::Zero();
  for (int a = 0; a < D; ++a) {
    const auto& drv = s.cell.driver[a];
    if (drv.control != geometry::AxisControl::stress) continue;
    const double load = s.cell.face_area(a) * (measured[a] - drv.target_stress);
    acc[a] = (load - drv.damping * s.cell.h_dot(a, a)) / drv.mass;
  }
  return acc;
}

// Below this many grains the per-grain loops run on one thread: a parallel region costs a few
// microseconds, more than the loop itself.
constexpr std::size_t kParallelGrains = 1024;

// Half kick of the spins; called inside a parallel region, its loops are shared among the threads.
template <int D>
void kick_spins(geometry::Particles<D>& p, double half) {
  const std::size_t n = p.size();
  for (int a = 0; a < kRotationDofs<D>; ++a) {
    double* w = p.w[a].data();
    const double* t = p.torque[a].data();
    const double* ii = p.inv_inertia.data();
#pragma omp for schedule(static) nowait
    for (std::size_t g = 0; g < n; ++g) w[g] += half * t[g] * ii[g];
  }
}

template <int D>
void kick(state::System<D>& s, double half) {
  auto& p = s.particles;
  const std::size_t n = p.size();
#pragma omp parallel if (n >= kParallelGrains)
  {
    for (int a = 0; a < D; ++a) {
      double* v = p.v[a].data();
      const double* f = p.f[a].data();
      const double* im = p.inv_mass.data();
#pragma omp for schedule(static) nowait
      for (std::size_t g = 0; g < n; ++g) v[g] += half * f[g] * im[g];
    }
    kick_spins(p, half);
  }
}

template <int D>
void drift(state::System<D>& s, const Mat<D>& h_old) {
  auto& p = s.particles;
  const double dt = s.time_step;
  const std::size_t n = p.size();
  const Mat<D> f = neighbor::periodic_affine_map(s.cell, h_old, s.cell.h);
  if (!f.isIdentity(0.0)) {
    const Mat<D> l = s.cell.affine_velocity_gradient();
#pragma omp parallel for schedule(static) if (n >= kParallelGrains)
    for (std::size_t g = 0; g < n; ++g) {
      Vec<D> v = p.velocity(g);
      p.set_position(g, f * p.position(g) + dt * v);
      p.set_velocity(g, v - dt * (l * v));
    }
  } else {
#pragma omp parallel if (n >= kParallelGrains)
    for (int a = 0; a < D; ++a) {
      double* x = p.x[a].data();
      const double* v = p.v[a].data();
#pragma omp for schedule(static) nowait
      for (std::size_t g = 0; g < n; ++g) x[g] += dt * v[g];
    }
  }
  if constexpr (D == 2)
    for (std::size_t g = 0; g < n; ++g) p.angle[g] += dt * p.w[0][g];
}

// First half kick then drift; one pass over the grain arrays when the periodic map is the identity.
template <int D>
void kick_and_drift(state::System<D>& s, double half, const Mat<D>& h_old) {
  if (!neighbor::periodic_affine_map(s.cell, h_old, s.cell.h).isIdentity(0.0)) {
    kick(s, half);
    drift(s, h_old);
    return;
  }
  auto& p = s.particles;
  const double dt = s.time_step;
  const std::size_t n = p.size();
#pragma omp parallel if (n >= kParallelGrains)
  {
    for (int a = 0; a < D; ++a) {
      double* x = p.x[a].data();
      double* v = p.v[a].data();
      const double* f = p.f[a].data();
      const double* im = p.inv_mass.data();
#pragma omp for schedule(static) nowait
      for (std::size_t g = 0; g < n; ++g) {
        v[g] += half * f[g] * im[g];
        x[g] += dt * v[g];
      }
    }
    kick_spins(p, half);
  }
  if constexpr (D == 2)
    for (std::size_t g = 0; g < n; ++g) p.angle[g] += dt * p.w[0][g];
}

// Axes whose stress the step needs: stress-driven ones, and strain-driven ones that move (their work).
template <int D>
std::array<bool, D> axes_needing_stress(const state::System<D>& s) {
  std::array<bool, D> need{};
  for (int a = 0; a < D; ++a)
    need[a] = s.cell.driver[a].control == geometry::AxisControl::stress || s.cell.driver[a].strain_rate != 0.0 ||
              s.cell.h_dot(a, a) != 0.0;
  return need;
}

template <int D>
Vec<D> stress_on_axes(state::System<D>& s, const std::array<bool, D>& need) {
  Vec<D> out = Vec<D>::Zero();
  for (int a = 0; a < D; ++a) {
    if (!need[a]) continue;
    if (s.cell.walled(a)) {
      out[a] = s.wall_force_upper[a] / s.cell.face_area(a);
    } else {
      if (!s.stress_current) {
        s.stress = love_weber_stress(s);
        s.stress_current = true;
      }
      out[a] = s.stress(a, a);
    }
  }
  return out;
}

}  // namespace

template <int D>
Vec<D> axis_stress(state::System<D>& s) {
  std::array<bool, D> every_axis;
  every_axis.fill(true);
  return stress_on_axes<D>(s, every_axis);
}

template <int D>
void prepare(state::System<D>& s) {
  s.cell.validate();
  s.contact.validate();
  s.neighbors.rebuild(s.particles, s.cell, s.pairs, s.wall_contacts);
  evaluate_forces(s);
}

template <int D>
void step(state::System<D>& s) {
  const double dt = s.time_step;
  const double half = 0.5 * dt;
  auto& cell = s.cell;

  const std::array<bool, D> need = axes_needing_stress<D>(s);
  const Vec<D> stress_before = stress_on_axes<D>(s, need);
  // The boundary's half kick and drift need nothing from the grains' kick: done first, so that the
  // grains' kick and drift can share one pass over their arrays when the cell is not deforming.
  const Vec<D> acc_before = boundary_acceleration(s, stress_before);
  for (int a = 0; a < D; ++a) {
    const auto& drv = cell.driver[a];
    if (drv.control == geometry::AxisControl::stress) cell.h_dot(a, a) += half * acc_before[a];
    else cell.h_dot(a, a) = -drv.strain_rate * cell.h_start(a, a);
  }
  const Mat<D> h_old = cell.h;
  cell.h += dt * cell.h_dot;
  kick_and_drift(s, half, h_old);
  s.time += dt;
  ++s.steps;

  guard_cell(s);
  double closure = 0.0;
  try {
    closure = s.neighbors.update(s.particles, cell, s.pairs, s.wall_contacts);
  } catch (const neighbor::RunawayMotion& e) {
    report_blown_grain(s, e.grain,
                       std::isfinite(e.moved)
                           ? fmt::format("moved by {:.4g} since the last neighbour build, more than the cell", e.moved)
                           : std::string("a position that is not finite"));
  }
  compute_forces(s, closure);
  const Vec<D> stress_after = stress_on_axes<D>(s, need);

  kick(s, half);
  const Vec<D> acc_after = boundary_acceleration(s, stress_after);
  for (int a = 0; a < D; ++a) {
    const auto& drv = cell.driver[a];
    const double dh = cell.h(a, a) - h_old(a, a);
    const double area = 0.5 * (cell.face_area(a) + h_old.determinant() / h_old(a, a));
    if (drv.control == geometry::AxisControl::stress) {
      s.energy.boundary_work -= drv.target_stress * area * dh;
      s.energy.boundary_dissipation += drv.damping * cell.h_dot(a, a) * cell.h_dot(a, a) * dt;
      cell.h_dot(a, a) += half * acc_after[a];
    } else {
      s.energy.boundary_work -= 0.5 * (stress_before[a] + stress_after[a]) * area * dh;
    }
  }
}

template <int D>
double shortest_contact_period(const state::System<D>& s, double overlap) {
  const auto& p = s.particles;
  if (p.size() == 0) return std::numeric_limits<double>::infinity();
  // The two lightest grains give the lightest pair; a wall contact (m_eff = m) is slower.
  std::vector<std::size_t> order(p.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  const std::size_t take = std::min<std::size_t>(2, order.size());
  std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(take), order.end(),
                    [&](std::size_t a, std::size_t b) { return p.mass[a] < p.mass[b]; });
  const std::size_t a = order[0], b = order[take - 1];
  const double m_eff = take == 2 ? p.mass[a] * p.mass[b] / (p.mass[a] + p.mass[b]) : p.mass[a];
  const double r_eff = take == 2 ? p.radius[a] * p.radius[b] / (p.radius[a] + p.radius[b]) : p.radius[a];
  const double k_n =
      std::visit([&](const auto& law) { return law.normal(overlap, r_eff).normal_stiffness; }, s.contact.elastic);
  return 2.0 * std::numbers::pi * std::sqrt(m_eff / k_n);
}

template void prepare(state::System<2>&);
template void prepare(state::System<3>&);
template void step(state::System<2>&);
template void step(state::System<3>&);
template Vec<2> axis_stress(state::System<2>&);
template Vec<3> axis_stress(state::System<3>&);
template double shortest_contact_period(const state::System<2>&, double);
template double shortest_contact_period(const state::System<3>&, double);

}  // namespace staircase::dynamics
