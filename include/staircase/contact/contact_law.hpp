#pragma once
// The contact model of an experiment: one elastic law (chosen once, dispatched outside the contact
// loop through std::visit, never per contact), Coulomb friction, and normal viscous damping at a
// fraction zeta of the critical damping computed with the instantaneous stiffness,
// eta_N = 2 zeta sqrt(m_eff K_N) (theory 4.2).
#include <stdexcept>
#include <string>
#include <variant>

#include "staircase/contact/hertz_mindlin.hpp"
#include "staircase/contact/linear_spring.hpp"

namespace staircase::contact {

using ElasticLaw = std::variant<LinearSpring, HertzMindlin>;

struct ContactModel {
  ElasticLaw elastic = LinearSpring{};
  double friction_coefficient = 0.0;       // mu between grains
  double wall_friction_coefficient = 0.0;  // mu between grains and walls (frictionless walls by default)
  double damping_ratio = 0.0;              // zeta, fraction of critical normal damping
  bool clip_attraction = true;             // total normal force clipped at zero (no attraction)
  // Sliding by the associated flow rule: a slip dilates the contact by mu per unit of slip (its
  // plastic overlap h_p, kept in the pair's history, falls) and a contact that opens stays at the
  // apex of its cone (h_p follows the overlap), as the limit theorems need (theory 10.3.1). Grain
  // pairs of a periodic cell only; set by the 3D SEM path for its kernel, not a dynamics option.
  bool associated_sliding = false;

  void validate() const {
    if (!(friction_coefficient >= 0.0)) throw std::invalid_argument("contact.friction must be >= 0");
    if (!(wall_friction_coefficient >= 0.0)) throw std::invalid_argument("contact.wall_friction must be >= 0");
    if (!(damping_ratio >= 0.0)) throw std::invalid_argument("contact.damping must be >= 0");
    std::visit(
        [](const auto& law) {
          using Law = std::decay_t<decltype(law)>;
          if constexpr (std::is_same_v<Law, LinearSpring>) {
            if (!(law.normal_stiffness > 0.0)) throw std::invalid_argument("contact.normal_stiffness must be > 0");
            if (!(law.tangential_stiffness >= 0.0))
              throw std::invalid_argument("contact.tangential_stiffness must be >= 0");
          } else {
            if (!(law.young_modulus > 0.0)) throw std::invalid_argument("contact.young_modulus must be > 0");
            if (!(law.poisson_ratio > -1.0 && law.poisson_ratio < 0.5))
              throw std::invalid_argument("contact.poisson_ratio must lie in (-1, 0.5)");
          }
        },
        elastic);
  }
};

}  // namespace staircase::contact
