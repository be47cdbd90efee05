#pragma once
// One contact, one time step: the force law of theory 4 applied to the kinematics of the contact
// points. Shared by grain-grain and grain-wall contacts; the caller supplies the normal n (from i to
// j, or from the grain to the wall), the overlap h, the relative velocity of the contact points
// v = v_j - v_i - (w_i x l_i n + w_j x l_j n) and the effective radius and mass. The levers are
// l = R - h/2 for grain pairs (one shared contact point, midway through the overlap: objective
// under rigid rotation, theory 4.1) and l = R for a grain on a (non-rotating) wall.
//
//   F_N = F_el(h) - eta_N v.n, eta_N = 2 zeta sqrt(m_eff K_N(h)), clipped at zero if asked;
//   F_T <- transported F_T; F_T <- F_T K_T/K_T,old if K_T dropped (Mindlin rescaling);
//   F_T <- F_T - K_T v_t dt; if |F_T| > mu F_N the spring slides back onto the Coulomb cone.
// Dissipation is returned for the energy ledger: viscous -(F_N - F_el) v_n dt, frictional
// (|F_T,trial| - mu F_N) mu F_N / K_T, and the elastic energy |F_T|^2 / (2 K_T) lost when K_T changes
// (rescaling when it drops, F_T kept when it grows).
#include <cmath>

#include "staircase/contact/normal_response.hpp"
#include "staircase/contact/tangential_transport.hpp"
#include "staircase/geometry/small_vector.hpp"

namespace staircase::contact {

template <int D>
struct ContactKinematics {
  KVec<D> normal;             // unit vector from i to j
  double overlap;             // h > 0 in contact
  KVec<D> relative_velocity;  // of the contact point of j relative to that of i
  double twist_angle;        // dt (w_i + w_j)/2 . n (3D), 0 in 2D
};

struct ContactParameters {
  double effective_radius;
  double effective_mass;
  double friction_coefficient;
  double damping_ratio;
  bool clip_attraction;
};

template <int D>
struct ContactOutcome {
  KVec<D> force;  // on j (on i: the opposite)
  double normal_force;
  bool sliding;
  double dissipated_damping;
  double dissipated_friction;
};

// Written without branches (selects only) so that the pair loop that inlines it vectorizes.
//
// Associated: the elastic overlap is h - h_p (plastic_overlap), and a trial outside the cone returns
// to it along the plastic flow normal to the cone, a slip lambda that dilates the contact by
// mu lambda: lambda = (|F_T,trial| - mu F_N) / (K_T + mu^2 K_N), h_p -= mu lambda, F_N = F_el(h - h_p)
// and F_T = mu F_N on the trial's direction (on the cone exactly; for Hertz the linearized lambda
// misses the curvature of F_el by a term of second order in the step). The flow does no plastic
// work (F_T . slip = mu F_N lambda = F_N . dilation): only the Mindlin rescaling dissipates.
template <int D, bool Associated, class ElasticLaw>
[[gnu::always_inline]] inline ContactOutcome<D> resolve_contact_with_flow(const ElasticLaw& law, const ContactKinematics<D>& kin,
                                                                          const ContactParameters& par, double dt,
                                                                          KVec<D>& tangential_force,
                                                                          double& previous_tangential_stiffness,
                                                                          double& plastic_overlap) {
  const double elastic_overlap = Associated ? kin.overlap - plastic_overlap : kin.overlap;
  const NormalResponse spring = law.normal(elastic_overlap, par.effective_radius);
  const double v_n = kin.relative_velocity.dot(kin.normal);
  const double eta = 2.0 * par.damping_ratio * std::sqrt(par.effective_mass * spring.normal_stiffness);
  const double f_total = spring.elastic_force - eta * v_n;
  const double f_n = (par.clip_attraction && f_total < 0.0) ? 0.0 : f_total;

  ContactOutcome<D> out;
  out.dissipated_damping = -(f_n - spring.elastic_force) * v_n * dt;

  transport_tangential_force<D>(tangential_force, kin.normal, kin.twist_angle);
  // Mindlin rescaling: when K_T drops, F_T <- F_T K_T / K_T,old, releasing (1 - ratio) of |F_T|^2 / (2 K_T,old).
  // When K_T grows instead, F_T is kept and the stored |F_T|^2 / (2 K_T) drops by
  // |F_T|^2 (1/K_T,old - 1/K_T) / 2: booked too, or the energy balance of theory 8.6 would not close.
  // (Two reciprocals serve every quotient: divisions dominate the cost of the vectorized loop.)
  const double k_t = spring.tangential_stiffness;
  const double k_old = previous_tangential_stiffness;
  const double inv_old = k_old > 0.0 ? 1.0 / k_old : 0.0;
  const double inv_new = k_t > 0.0 ? 1.0 / k_t : 0.0;
  const bool softened = k_t < k_old;
  const double ratio = softened ? k_t * inv_old : 1.0;
  const double f_t2 = tangential_force.squaredNorm();
  const double released = softened ? 0.5 * f_t2 * inv_old * (1.0 - ratio)
                                   : (k_old > 0.0 ? 0.5 * f_t2 * (inv_old - inv_new) : 0.0);
  tangential_force *= ratio;
  previous_tangential_stiffness = k_t;

  const KVec<D> v_t = kin.relative_velocity - v_n * kin.normal;
  tangential_force -= (k_t * dt) * v_t;
  const double limit = par.friction_coefficient * (f_n > 0.0 ? f_n : 0.0);
  const double trial2 = tangential_force.squaredNorm();
  const bool sliding = trial2 > limit * limit;
  const double trial = std::sqrt(trial2);
  if constexpr (Associated) {
    const double mu = par.friction_coefficient;
    const double slip = sliding ? (trial - limit) / (k_t + mu * mu * spring.normal_stiffness) : 0.0;
    plastic_overlap -= mu * slip;
    const NormalResponse dilated = law.normal(elastic_overlap + mu * slip, par.effective_radius);
    const double f_dilated = dilated.elastic_force - eta * v_n;
    const double f_n_after = sliding ? ((par.clip_attraction && f_dilated < 0.0) ? 0.0 : f_dilated) : f_n;
    const double limit_after = mu * (f_n_after > 0.0 ? f_n_after : 0.0);
    tangential_force *= sliding ? limit_after / trial : 1.0;
    out.dissipated_damping = -(f_n_after - (sliding ? dilated.elastic_force : spring.elastic_force)) * v_n * dt;
    out.dissipated_friction = released;
    out.sliding = sliding;
    out.normal_force = f_n_after;
    out.force = f_n_after * kin.normal + tangential_force;
    return out;
  }
  tangential_force *= sliding ? limit / trial : 1.0;
  out.dissipated_friction = released + (sliding ? (trial - limit) * limit * inv_new : 0.0);
  out.sliding = sliding;
  out.normal_force = f_n;
  out.force = f_n * kin.normal + tangential_force;
  return out;
}

// The Coulomb slider without dilatancy (the dynamics' law).
template <int D, class ElasticLaw>
[[gnu::always_inline]] inline ContactOutcome<D> resolve_contact(const ElasticLaw& law, const ContactKinematics<D>& kin,
                                                                const ContactParameters& par, double dt,
                                                                KVec<D>& tangential_force,
                                                                double& previous_tangential_stiffness) {
  double no_plastic_overlap = 0.0;
  return resolve_contact_with_flow<D, false>(law, kin, par, dt, tangential_force, previous_tangential_stiffness,
                                             no_plastic_overlap);
}

}  // namespace staircase::contact
