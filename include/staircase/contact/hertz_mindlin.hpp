#pragma once
// Simplified Hertz-Mindlin law (theory 4.2) for grains of one elastic material:
//   F_N = (4/3) E* sqrt(R* h) h,   E* = E / (2 (1 - nu^2)),   R* = R_i R_j / (R_i + R_j),
//   K_N = dF_N/dh = 2 E* sqrt(R* h),   K_T = alpha_T K_N,   alpha_T = 2 (1 - nu) / (2 - nu).
// For two equal spheres of diameter a this is F_N = (Etilde sqrt(a) / 3) h^(3/2) with
// Etilde = E / (1 - nu^2). A grain against a flat wall of the same material has R* = R_i and the same
// E*. The incremental tangential force and its rescaling when K_T drops live in the Coulomb update.
#include <cmath>

#include "staircase/contact/normal_response.hpp"

namespace staircase::contact {

struct HertzMindlin {
  double young_modulus = 0.0;  // E [stress]
  double poisson_ratio = 0.0;  // nu

  double effective_modulus() const { return young_modulus / (2.0 * (1.0 - poisson_ratio * poisson_ratio)); }
  double tangential_ratio() const { return 2.0 * (1.0 - poisson_ratio) / (2.0 - poisson_ratio); }

  NormalResponse normal(double overlap, double effective_radius) const {
    const double root = std::sqrt(effective_radius * overlap);
    const double k_n = 2.0 * effective_modulus() * root;
    return {k_n * overlap * (2.0 / 3.0), k_n, tangential_ratio() * k_n};
  }
  // dK_T/dh = alpha_T E* sqrt(R* / h): the SEM tangent of a contact whose K_T falls (Mindlin rescaling).
  double tangential_slope(double overlap, double effective_radius) const {
    return overlap > 0.0 ? tangential_ratio() * effective_modulus() * std::sqrt(effective_radius / overlap) : 0.0;
  }
  // (8/15) E* sqrt(R*) h^(5/2): integral of F_N dh.
  double normal_energy(double overlap, double effective_radius) const {
    return (8.0 / 15.0) * effective_modulus() * std::sqrt(effective_radius * overlap) * overlap * overlap;
  }
};

}  // namespace staircase::contact
