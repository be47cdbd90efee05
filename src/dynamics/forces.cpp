#include "staircase/dynamics/forces.hpp"

#include <omp.h>

#include <cmath>
#include <vector>

#include "staircase/contact/interaction.hpp"

namespace staircase::dynamics {
namespace {

// Per-pair results kept for the parallel gather.
template <int D>
struct PairScratch {
  std::array<std::vector<double>, D> force;
  std::array<std::vector<double>, kRotationDofs<D>> moment;  // n x F_T
  std::vector<double> half_overlap;                          // h / 2: the lever of grain g is R_g - h / 2
  void resize(std::size_t n) {
    for (auto& a : force) a.resize(n);
    for (auto& a : moment) a.resize(n);
    half_overlap.resize(n);
  }
};

template <int D>
struct KernelContext {
  const geometry::Particles<D>& p;
  const Mat<D>& h;
  Mat<D> velocity_gradient;  // affine flow of a periodic cell
  bool affine;
  double dt;
  double friction;
  double damping;
  bool clip;
};

// Resolves pair c; returns false when the pair is not touching (its history is then cleared).
// The contact point is taken midway through the overlap, at R_i - h/2 from i and R_j - h/2 from j,
// both for the relative velocity and for the torques: the two grains then share one contact point,
// so a rigid rotation of the pair gives no tangential relative velocity (objectivity, SPEC 2.3) and
// the pair's torques conserve angular momentum. With levers R_i and R_j (contact points h apart) a
// rigid spin w would load the spring by K_T h |w| per unit time.
template <int D, class Law>
inline bool resolve_pair(const Law& law, const KernelContext<D>& k, neighbor::PairList<D>& pairs, std::size_t c,
                         Vec<D>& force, RotVec<D>& lever_moment, double& half_overlap, double& dissipated_damping,
                         double& dissipated_friction) {
  const auto& p = k.p;
  const std::uint32_t i = pairs.i[c];
  const std::uint32_t j = pairs.j[c];
  Vec<D> l;
  for (int a = 0; a < D; ++a) l[a] = p.x[a][j] - p.x[a][i];
  bool shifted = false;
  for (int a = 0; a < D; ++a) shifted |= pairs.image[a][c] != 0;
  if (shifted) l += k.h * pairs.image_vector(c);
  const double ri = p.radius[i];
  const double rj = p.radius[j];
  const double contact_distance = ri + rj;
  const double r2 = l.squaredNorm();
  auto& hist = pairs.history;
  if (r2 >= contact_distance * contact_distance) {
    if (hist.tangential_stiffness[c] != 0.0 || hist.normal_force[c] != 0.0) hist.clear_entry(c);
    return false;
  }
  const double distance = std::sqrt(r2);
  contact::ContactKinematics<D> kin;
  kin.normal = l / distance;
  kin.overlap = contact_distance - distance;
  const RotVec<D> wi = p.spin(i);
  const RotVec<D> wj = p.spin(j);
  half_overlap = 0.5 * kin.overlap;
  kin.relative_velocity =
      p.velocity(j) - p.velocity(i) - cross<D>((ri - half_overlap) * wi + (rj - half_overlap) * wj, kin.normal);
  if (k.affine) kin.relative_velocity += k.velocity_gradient * l;
  if constexpr (D == 3) kin.twist_angle = 0.5 * k.dt * (wi + wj).dot(kin.normal);
  else kin.twist_angle = 0.0;

  const contact::ContactParameters par{ri * rj / contact_distance,
                                       p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j]), k.friction, k.damping, k.clip};
  Vec<D> ft = hist.tangential(c);
  const contact::ContactOutcome<D> out =
      contact::resolve_contact<D>(law, kin, par, k.dt, ft, hist.tangential_stiffness[c]);
  hist.set_tangential(c, ft);
  hist.normal_force[c] = out.normal_force;
  hist.sliding[c] = out.sliding ? 1 : 0;
  force = out.force;
  lever_moment = moment<D>(kin.normal, ft);
  dissipated_damping += out.dissipated_damping;
  dissipated_friction += out.dissipated_friction;
  return true;
}

template <int D>
inline void add_to_grain(geometry::Particles<D>& p, std::uint32_t g, const Vec<D>& f, const RotVec<D>& t) {
  for (int a = 0; a < D; ++a) p.f[a][g] += f[a];
  for (int a = 0; a < kRotationDofs<D>; ++a) p.torque[a][g] += t[a];
}

template <int D, class Law>
void pair_forces(System<D>& s, const Law& law, const KernelContext<D>& k, PairScratch<D>& scratch) {
  auto& p = s.particles;
  auto& pairs = s.pairs;
  const std::size_t n_pairs = pairs.size();
  double damping = 0.0, friction = 0.0;
  const int threads = omp_get_max_threads();
  if (threads <= 1 || n_pairs < 2048) {
    for (std::size_t c = 0; c < n_pairs; ++c) {
      Vec<D> f;
      RotVec<D> m;
      double ho;
      if (!resolve_pair(law, k, pairs, c, f, m, ho, damping, friction)) continue;
      const std::uint32_t i = pairs.i[c], j = pairs.j[c];
      add_to_grain<D>(p, i, -f, -(p.radius[i] - ho) * m);
      add_to_grain<D>(p, j, f, -(p.radius[j] - ho) * m);
    }
  } else {
    scratch.resize(n_pairs);
    const auto& inc = s.neighbors.incidence();
    const std::size_t n = p.size();
#pragma omp parallel reduction(+ : damping, friction)
    {
#pragma omp for schedule(static)
      for (std::size_t c = 0; c < n_pairs; ++c) {
        Vec<D> f;
        RotVec<D> m;
        double ho = 0.0;
        if (!resolve_pair(law, k, pairs, c, f, m, ho, damping, friction)) {
          f.setZero();
          m.setZero();
        }
        for (int a = 0; a < D; ++a) scratch.force[a][c] = f[a];
        for (int a = 0; a < kRotationDofs<D>; ++a) scratch.moment[a][c] = m[a];
        scratch.half_overlap[c] = ho;
      }
#pragma omp for schedule(static)
      for (std::size_t g = 0; g < n; ++g) {
        for (std::uint32_t e = inc.offsets[g]; e < inc.offsets[g + 1]; ++e) {
          const std::uint32_t c = inc.entries[e] >> 1;
          const bool is_j = inc.entries[e] & 1u;
          Vec<D> f;
          RotVec<D> m;
          for (int a = 0; a < D; ++a) f[a] = scratch.force[a][c];
          for (int a = 0; a < kRotationDofs<D>; ++a) m[a] = scratch.moment[a][c];
          const double lever = p.radius[g] - scratch.half_overlap[c];
          if (is_j) add_to_grain<D>(p, static_cast<std::uint32_t>(g), f, -lever * m);
          else add_to_grain<D>(p, static_cast<std::uint32_t>(g), -f, -lever * m);
        }
      }
    }
  }
  s.energy.damping_dissipation += damping;
  s.energy.friction_dissipation += friction;
}

template <int D, class Law>
void wall_forces(System<D>& s, const Law& law, const KernelContext<D>& k) {
  auto& p = s.particles;
  auto& walls = s.wall_contacts;
  auto& hist = walls.history;
  s.wall_force_lower.fill(0.0);
  s.wall_force_upper.fill(0.0);
  for (std::size_t c = 0; c < walls.size(); ++c) {
    const std::uint32_t g = walls.particle[c];
    const int axis = walls.wall[c] / 2;
    const bool upper = walls.wall[c] % 2 == 1;
    const double r = p.radius[g];
    const double gap = upper ? s.cell.h(axis, axis) - p.x[axis][g] : p.x[axis][g];
    if (gap >= r) {
      if (hist.tangential_stiffness[c] != 0.0 || hist.normal_force[c] != 0.0) hist.clear_entry(c);
      continue;
    }
    contact::ContactKinematics<D> kin;
    kin.normal = Vec<D>::Unit(axis) * (upper ? 1.0 : -1.0);
    kin.overlap = r - gap;
    const Vec<D> x = p.position(g);
    Vec<D> v_grain = p.velocity(g);
    if (k.affine) v_grain += k.velocity_gradient * x;
    const Vec<D> v_wall = upper ? Vec<D>(Vec<D>::Unit(axis) * s.cell.h_dot(axis, axis)) : Vec<D>(Vec<D>::Zero());
    const RotVec<D> w = p.spin(g);
    kin.relative_velocity = v_wall - v_grain - cross<D>(r * w, kin.normal);
    if constexpr (D == 3) kin.twist_angle = 0.5 * k.dt * w.dot(kin.normal);
    else kin.twist_angle = 0.0;
    const contact::ContactParameters par{r, p.mass[g], s.contact.wall_friction_coefficient, k.damping, k.clip};
    Vec<D> ft = hist.tangential(c);
    double ddamp = 0.0, dfric = 0.0;
    const contact::ContactOutcome<D> out = contact::resolve_contact<D>(law, kin, par, k.dt, ft, hist.tangential_stiffness[c]);
    ddamp += out.dissipated_damping;
    dfric += out.dissipated_friction;
    hist.set_tangential(c, ft);
    hist.normal_force[c] = out.normal_force;
    hist.sliding[c] = out.sliding ? 1 : 0;
    add_to_grain<D>(p, g, -out.force, -r * moment<D>(kin.normal, ft));
    (upper ? s.wall_force_upper : s.wall_force_lower)[axis] += out.normal_force;
    s.energy.damping_dissipation += ddamp;
    s.energy.friction_dissipation += dfric;
  }
}

template <int D>
PairScratch<D>& scratch_for() {
  static thread_local PairScratch<D> scratch;
  return scratch;
}

}  // namespace

template <int D>
void compute_forces(System<D>& s) {
  auto& p = s.particles;
  for (auto& a : p.f) std::fill(a.begin(), a.end(), 0.0);
  for (auto& a : p.torque) std::fill(a.begin(), a.end(), 0.0);
  KernelContext<D> k{p, s.cell.h, s.cell.affine_velocity_gradient(), false, s.time_step,
                     s.contact.friction_coefficient, s.contact.damping_ratio, s.contact.clip_attraction};
  k.affine = k.velocity_gradient.squaredNorm() > 0.0;
  std::visit(
      [&](const auto& law) {
        pair_forces<D>(s, law, k, scratch_for<D>());
        wall_forces<D>(s, law, k);
      },
      s.contact.elastic);
  s.stress_current = false;
}

template <int D>
void evaluate_forces(System<D>& s) {
  const double dt = s.time_step;
  s.time_step = 0.0;
  compute_forces(s);
  s.time_step = dt;
}

template <int D>
Mat<D> love_weber_stress(const System<D>& s) {
  const auto& p = s.particles;
  Mat<D> sum = Mat<D>::Zero();
  const auto& pairs = s.pairs;
  for (std::size_t c = 0; c < pairs.size(); ++c) {
    const double fn = pairs.history.normal_force[c];
    const Vec<D> ft = pairs.history.tangential(c);
    if (fn == 0.0 && ft.squaredNorm() == 0.0) continue;
    const std::uint32_t i = pairs.i[c], j = pairs.j[c];
    const Vec<D> l = p.position(j) - p.position(i) + s.cell.h * pairs.image_vector(c);
    const Vec<D> f = fn * l.normalized() + ft;
    sum += f * l.transpose();
  }
  const auto& walls = s.wall_contacts;
  for (std::size_t c = 0; c < walls.size(); ++c) {
    const double fn = walls.history.normal_force[c];
    if (fn == 0.0) continue;
    const std::uint32_t g = walls.particle[c];
    const int axis = walls.wall[c] / 2;
    const Vec<D> n = Vec<D>::Unit(axis) * (walls.wall[c] % 2 == 1 ? 1.0 : -1.0);
    const Vec<D> f = fn * n + walls.history.tangential(c);
    sum += f * (p.radius[g] * n).transpose();
  }
  for (std::size_t g = 0; g < p.size(); ++g) {
    const Vec<D> v = p.velocity(g);
    sum += p.mass[g] * v * v.transpose();
  }
  return sum / s.cell.volume();
}

template <int D>
double grain_kinetic_energy(const System<D>& s) {
  const auto& p = s.particles;
  double e = 0.0;
  for (std::size_t g = 0; g < p.size(); ++g)
    e += 0.5 * (p.mass[g] * p.velocity(g).squaredNorm() + p.inertia[g] * p.spin(g).squaredNorm());
  return e;
}

template <int D>
double boundary_kinetic_energy(const System<D>& s) {
  double e = 0.0;
  for (int a = 0; a < D; ++a)
    if (s.cell.driver[a].control == geometry::AxisControl::stress)
      e += 0.5 * s.cell.driver[a].mass * s.cell.h_dot(a, a) * s.cell.h_dot(a, a);
  return e;
}

template <int D>
double elastic_energy(const System<D>& s) {
  const auto& p = s.particles;
  double e = 0.0;
  std::visit(
      [&](const auto& law) {
        auto add = [&](const neighbor::ContactHistory<D>& hist, std::size_t c, double overlap, double r_eff) {
          if (overlap <= 0.0) return;
          e += law.normal_energy(overlap, r_eff);
          const double kt = hist.tangential_stiffness[c];
          if (kt > 0.0) e += 0.5 * hist.tangential(c).squaredNorm() / kt;
        };
        for (std::size_t c = 0; c < s.pairs.size(); ++c) {
          const std::uint32_t i = s.pairs.i[c], j = s.pairs.j[c];
          const Vec<D> l = p.position(j) - p.position(i) + s.cell.h * s.pairs.image_vector(c);
          const double ri = p.radius[i], rj = p.radius[j];
          add(s.pairs.history, c, ri + rj - l.norm(), ri * rj / (ri + rj));
        }
        for (std::size_t c = 0; c < s.wall_contacts.size(); ++c) {
          const std::uint32_t g = s.wall_contacts.particle[c];
          const int axis = s.wall_contacts.wall[c] / 2;
          const bool upper = s.wall_contacts.wall[c] % 2 == 1;
          const double gap = upper ? s.cell.h(axis, axis) - p.x[axis][g] : p.x[axis][g];
          add(s.wall_contacts.history, c, p.radius[g] - gap, p.radius[g]);
        }
      },
      s.contact.elastic);
  return e;
}

template void compute_forces(System<2>&);
template void compute_forces(System<3>&);
template void evaluate_forces(System<2>&);
template void evaluate_forces(System<3>&);
template Mat<2> love_weber_stress(const System<2>&);
template Mat<3> love_weber_stress(const System<3>&);
template double grain_kinetic_energy(const System<2>&);
template double grain_kinetic_energy(const System<3>&);
template double boundary_kinetic_energy(const System<2>&);
template double boundary_kinetic_energy(const System<3>&);
template double elastic_energy(const System<2>&);
template double elastic_energy(const System<3>&);

}  // namespace staircase::dynamics
