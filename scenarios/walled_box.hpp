#pragma once
// The rectangular 2D cell of the hand-built SEM and limit-analysis tests: four walls, the lower of
// each axis fixed at 0 and the upper at the given width or height; strains measured from here. No
// grains yet.
#include "staircase/state/system.hpp"

namespace staircase::scenarios {

// Contact law and wall controls left at their defaults.
inline state::System<2> walled_box(double width, double height) {
  state::System<2> s;
  s.cell.h = Mat<2>::Zero();
  s.cell.h(0, 0) = width;
  s.cell.h(1, 1) = height;
  s.cell.h_start = s.cell.h;
  s.cell.boundary.fill(geometry::AxisBoundary::walls);
  return s;
}

// The box of the limit-analysis tests: linear springs K_N = 1e5, K_T = K_N / 2, friction mu between
// grains and wall_mu on the walls.
inline state::System<2> frictional_walled_box(double width, double height, double mu, double wall_mu) {
  auto s = walled_box(width, height);
  s.contact.elastic = contact::LinearSpring{1e5, 5e4};
  s.contact.friction_coefficient = mu;
  s.contact.wall_friction_coefficient = wall_mu;
  s.neighbors.skin = 0.1;
  s.time_step = 1e-3;
  return s;
}

}  // namespace staircase::scenarios
