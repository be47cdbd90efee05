#pragma once
// One contact, one time step: the force law of SPEC 2 applied to the kinematics of the contact
// points. Shared by grain-grain and grain-wall contacts; the caller supplies the normal n (from i to
// j, or from the grain to the wall), the overlap h, the relative velocity of the contact points
// v = v_j - v_i - (w_i x l_i n + w_j x l_j n) and the effective radius and mass. The levers are
// l = R - h/2 for grain pairs (one shared contact point, midway through the overlap: objective
// under rigid rotation, SPEC 2.3) and l = R for a grain on a (non-rotating) wall.
//
//   F_N = F_el(h) - eta_N v.n, eta_N = 2 zeta sqrt(m_eff K_N(h)), clipped at zero if asked;
//   F_T <- transported F_T; F_T <- F_T K_T/K_T,old if K_T dropped (Mindlin rescaling);
//   F_T <- F_T - K_T v_t dt; if |F_T| > mu F_N the spring slides back onto the Coulomb cone.
// Dissipation is returned for the energy ledger: viscous -(F_N - F_el) v_n dt, frictional
// (|F_T,trial| - mu F_N) mu F_N / K_T, and the energy the Mindlin rescaling removes.
#include <cmath>

#include "staircase/contact/normal_response.hpp"
#include "staircase/contact/tangential_transport.hpp"
#include "staircase/geometry/vector_types.hpp"

namespace staircase::contact {

template <int D>
struct ContactKinematics {
  Vec<D> normal;             // unit vector from i to j
  double overlap;            // h > 0 in contact
  Vec<D> relative_velocity;  // of the contact point of j relative to that of i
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
  Vec<D> force;  // on j (on i: the opposite)
  double normal_force;
  bool sliding;
  double dissipated_damping;
  double dissipated_friction;
};

template <int D, class ElasticLaw>
inline ContactOutcome<D> resolve_contact(const ElasticLaw& law, const ContactKinematics<D>& kin,
                                         const ContactParameters& par, double dt, Vec<D>& tangential_force,
                                         double& previous_tangential_stiffness) {
  const NormalResponse spring = law.normal(kin.overlap, par.effective_radius);
  const double v_n = kin.relative_velocity.dot(kin.normal);
  const double eta = 2.0 * par.damping_ratio * std::sqrt(par.effective_mass * spring.normal_stiffness);
  double f_n = spring.elastic_force - eta * v_n;
  if (par.clip_attraction && f_n < 0.0) f_n = 0.0;

  ContactOutcome<D> out;
  out.dissipated_damping = -(f_n - spring.elastic_force) * v_n * dt;
  out.dissipated_friction = 0.0;

  transport_tangential_force<D>(tangential_force, kin.normal, kin.twist_angle);
  const double k_t = spring.tangential_stiffness;
  if (k_t < previous_tangential_stiffness && previous_tangential_stiffness > 0.0) {
    const double ratio = k_t / previous_tangential_stiffness;
    // |F_T|^2 / (2 K_T) before and after: the rescaling releases (1 - ratio) of the old energy.
    out.dissipated_friction += 0.5 * tangential_force.squaredNorm() / previous_tangential_stiffness * (1.0 - ratio);
    tangential_force *= ratio;
  }
  previous_tangential_stiffness = k_t;

  const Vec<D> v_t = kin.relative_velocity - v_n * kin.normal;
  tangential_force -= (k_t * dt) * v_t;
  const double limit = par.friction_coefficient * (f_n > 0.0 ? f_n : 0.0);
  const double trial2 = tangential_force.squaredNorm();
  out.sliding = false;
  if (trial2 > limit * limit) {
    const double trial = std::sqrt(trial2);
    if (k_t > 0.0) out.dissipated_friction += (trial - limit) * limit / k_t;
    tangential_force *= limit / trial;
    out.sliding = true;
  }
  out.normal_force = f_n;
  out.force = f_n * kin.normal + tangential_force;
  return out;
}

}  // namespace staircase::contact
