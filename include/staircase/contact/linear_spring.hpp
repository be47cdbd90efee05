#pragma once
// Linear Cundall-Strack normal and tangential springs (theory 4.2): F_N = K_N h, tangential stiffness
// K_T constant. In 2D the stiffnesses are forces per unit length per unit thickness.
#include "staircase/contact/normal_response.hpp"

namespace staircase::contact {

struct LinearSpring {
  double normal_stiffness = 0.0;      // K_N [force/length]
  double tangential_stiffness = 0.0;  // K_T [force/length]

  NormalResponse normal(double overlap, double /*effective_radius*/) const {
    return {normal_stiffness * overlap, normal_stiffness, tangential_stiffness};
  }
  // dK_T/dh: the tangent of the SEM needs it where K_T changes with the overlap.
  double tangential_slope(double /*overlap*/, double /*effective_radius*/) const { return 0.0; }
  // Elastic energy stored in the normal spring, integral of F_N dh.
  double normal_energy(double overlap, double /*effective_radius*/) const {
    return 0.5 * normal_stiffness * overlap * overlap;
  }
};

}  // namespace staircase::contact
