#pragma once
// Objective transport of the tangential force between steps (theory 4.3): the stored force is projected
// onto the new tangent plane with its magnitude kept (this follows the rotation of the normal), then
// turned about the normal by the mean spin of the pair (3D only; in 2D the spin is normal to the
// plane and has no component along n). A rigid rotation of a loaded pair thus leaves |F_T| and its
// orientation relative to the pair unchanged.
#include <cmath>

#include "staircase/geometry/small_vector.hpp"

namespace staircase::contact {

// Branch-free: a zero force stays zero (after = 0 selects a unit scale).
template <int D>
[[gnu::always_inline]] inline void transport_tangential_force(KVec<D>& tangential_force, const KVec<D>& normal,
                                                              double twist_angle) {
  const double before = tangential_force.squaredNorm();
  tangential_force -= normal.dot(tangential_force) * normal;
  if constexpr (D == 3) tangential_force += twist_angle * cross<D>(normal, tangential_force);
  const double after = tangential_force.squaredNorm();
  tangential_force *= after > 0.0 ? std::sqrt(before / after) : 1.0;
}

}  // namespace staircase::contact
