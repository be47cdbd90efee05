#pragma once
// Equal disks on a triangular lattice in a periodic cell, each pressed on its six neighbours with the
// overlap h (spacing 2R - h): columns x rows grains, rows even so that the cell is periodic. The
// exact elastic moduli of docs/validation.md 5.3: B = (sqrt 3 / 2) K_N, G = (sqrt 3 / 4)(K_N + K_T), whatever
// the spacing (in 2D the moduli have the units of K_N).
#include <cmath>
#include <stdexcept>

#include "staircase/state/system.hpp"

namespace staircase::scenarios {

struct TriangularLatticeDef {
  int columns = 6;
  int rows = 6;             // even
  double radius = 0.5;
  double overlap = 1e-9;    // tiny: an unstressed lattice whose contacts still carry (negligible) force
  double density = 1.0;
};

inline state::System<2> triangular_lattice(const TriangularLatticeDef& def, const contact::ContactModel& model) {
  if (def.rows % 2 != 0 || def.rows < 4 || def.columns < 3)
    throw std::invalid_argument("triangular_lattice: rows must be even and >= 4, columns >= 3");
  const double spacing = 2.0 * def.radius - def.overlap;
  const double row_height = 0.5 * std::sqrt(3.0) * spacing;
  state::System<2> s;
  s.cell.h = Mat<2>::Zero();
  s.cell.h(0, 0) = def.columns * spacing;
  s.cell.h(1, 1) = def.rows * row_height;
  s.cell.h_start = s.cell.h;
  s.cell.boundary.fill(geometry::AxisBoundary::periodic);
  for (int r = 0; r < def.rows; ++r)
    for (int c = 0; c < def.columns; ++c)
      s.particles.add(Vec<2>((c + 0.25 + 0.5 * (r % 2)) * spacing, (r + 0.5) * row_height), def.radius, def.density);
  s.contact = model;
  s.neighbors.skin = 0.1 * def.radius;
  return s;
}

}  // namespace staircase::scenarios
