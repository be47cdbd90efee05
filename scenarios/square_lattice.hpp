#pragma once
// Equal grains on a square (2D) or simple cubic (3D) lattice, each pressed on its 2d neighbours with
// the same overlap h: the lattice spacing is 2R - h. Periodic along every axis (the cell holds
// cells_per_side^d grains, spacing times cells_per_side wide), or framed by walls that the outer
// grains touch with the same overlap, the fixed walls at x_k = 0. In equilibrium by symmetry; the
// Love-Weber stress has the closed form sigma_kk = F_N(h) (2R - h) / (2R - h)^d (docs/validation.md 2.2).
#include <stdexcept>

#include "staircase/state/system.hpp"

namespace staircase::scenarios {

struct SquareLatticeDef {
  int cells_per_side = 4;  // grains along each axis (>= 3 for a periodic cell)
  double radius = 0.5;     // [length]
  double overlap = 0.01;   // h between neighbours (and with the walls) [length]
  double density = 1.0;    // [mass/length^d]
  double skin = 0.0;       // [length]; 0: 10% of the radius
  bool walls = false;      // walls on every axis instead of periodic images
};

// The soft linear springs of the lattice tests: K_N = 1e3, K_T = K_N / 2, no friction, no damping.
inline contact::ContactModel soft_springs() {
  contact::ContactModel model;
  model.elastic = contact::LinearSpring{1e3, 500.0};
  return model;
}

template <int D>
state::System<D> square_lattice(const SquareLatticeDef& def, const contact::ContactModel& model) {
  if (def.cells_per_side < (def.walls ? 1 : 3))
    throw std::invalid_argument("square_lattice: cells_per_side must be >= 3 in a periodic cell");
  const double spacing = 2.0 * def.radius - def.overlap;
  const int n = def.cells_per_side;
  state::System<D> s;
  // Walls: first grain centre at R - h from the wall, last at the same distance from the other wall.
  const double first = def.walls ? def.radius - def.overlap : 0.5 * spacing;
  const double size = def.walls ? 2.0 * first + (n - 1) * spacing : n * spacing;
  s.cell.h = Mat<D>::Identity() * size;
  s.cell.h_start = s.cell.h;
  s.cell.boundary.fill(def.walls ? geometry::AxisBoundary::walls : geometry::AxisBoundary::periodic);
  int total = 1;
  for (int a = 0; a < D; ++a) total *= n;
  for (int k = 0; k < total; ++k) {
    Vec<D> x;
    int rest = k;
    for (int a = 0; a < D; ++a) {
      x[a] = first + (rest % n) * spacing;
      rest /= n;
    }
    s.particles.add(x, def.radius, def.density);
  }
  s.contact = model;
  s.neighbors.skin = def.skin > 0.0 ? def.skin : 0.1 * def.radius;
  return s;
}

}  // namespace staircase::scenarios
