#pragma once
// Two grains approaching head-on along x in a periodic cell much larger than they are: the
// normal-impact problems of docs/validation.md 1 (spring-dashpot restitution, Hertz impact). Velocities are given
// in the centre-of-mass frame, so the pair stays near the middle of the cell and never meets an image.
// Grain 0 (i) is on the left, moving towards +x; grain 1 (j) on the right, moving towards -x; the
// normal n from i to j is +x and the overlap is h = R_i + R_j - (x_j - x_i).
#include <stdexcept>

#include "staircase/state/system.hpp"

namespace staircase::scenarios {

struct TwoGrainCollisionDef {
  double radius_i = 0.5;        // [length]
  double radius_j = 0.5;        // [length]
  double density = 1.0;         // [mass/length^d]; per unit thickness in 2D
  double approach_speed = 1.0;  // relative normal speed v_i - v_j > 0 [length/time]
  double initial_gap = 0.0;     // surface-to-surface distance at t = 0 [length]; 0: 1% of R_i + R_j
  double cell_size = 0.0;       // edge of the periodic cube [length]; 0: 10 (R_i + R_j)
  double skin = 0.0;            // Verlet skin [length]; 0: twice the initial gap
};

template <int D>
state::System<D> two_grain_collision(const TwoGrainCollisionDef& def, const contact::ContactModel& model,
                                        double time_step) {
  const double contact_distance = def.radius_i + def.radius_j;
  const double gap = def.initial_gap > 0.0 ? def.initial_gap : 0.01 * contact_distance;
  const double size = def.cell_size > 0.0 ? def.cell_size : 10.0 * contact_distance;
  if (!(def.approach_speed > 0.0)) throw std::invalid_argument("two_grain_collision: approach_speed must be > 0");
  state::System<D> s;
  s.cell.h = Mat<D>::Identity() * size;
  s.cell.h_start = s.cell.h;
  s.cell.boundary.fill(geometry::AxisBoundary::periodic);
  Vec<D> centre = Vec<D>::Constant(0.5 * size);
  Vec<D> xi = centre, xj = centre;
  xi[0] -= 0.5 * (contact_distance + gap);
  xj[0] += 0.5 * (contact_distance + gap);
  s.particles.add(xi, def.radius_i, def.density);
  s.particles.add(xj, def.radius_j, def.density);
  const double mi = s.particles.mass[0], mj = s.particles.mass[1];
  Vec<D> vi = Vec<D>::Zero(), vj = Vec<D>::Zero();
  vi[0] = def.approach_speed * mj / (mi + mj);
  vj[0] = -def.approach_speed * mi / (mi + mj);
  s.particles.set_velocity(0, vi);
  s.particles.set_velocity(1, vj);
  s.contact = model;
  s.neighbors.skin = def.skin > 0.0 ? def.skin : 2.0 * gap;
  s.time_step = time_step;
  return s;
}

// Overlap of the two grains of a two_grain_collision system (negative when apart).
template <int D>
double pair_overlap(const state::System<D>& s, std::size_t i = 0, std::size_t j = 1) {
  return s.particles.radius[i] + s.particles.radius[j] - (s.particles.position(j) - s.particles.position(i)).norm();
}

}  // namespace staircase::scenarios
