#pragma once
// Objective transport of the tangential force between steps (SPEC 2.3): the stored force is projected
// onto the new tangent plane with its magnitude kept (this follows the rotation of the normal), then
// turned about the normal by the mean spin of the pair (3D only; in 2D the spin is normal to the
// plane and has no component along n). A rigid rotation of a loaded pair thus leaves |F_T| and its
// orientation relative to the pair unchanged.
#include <cmath>

#include "staircase/geometry/vector_types.hpp"

namespace staircase::contact {

template <int D>
inline void transport_tangential_force(Vec<D>& tangential_force, const Vec<D>& normal, double twist_angle) {
  const double before = tangential_force.squaredNorm();
  if (before == 0.0) return;
  tangential_force -= normal * normal.dot(tangential_force);
  if constexpr (D == 3) tangential_force += twist_angle * normal.cross(tangential_force);
  const double after = tangential_force.squaredNorm();
  if (after > 0.0) tangential_force *= std::sqrt(before / after);
}

}  // namespace staircase::contact
